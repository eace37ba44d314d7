#include "coordinator/fold_log.hpp"

#include <filesystem>
#include <stdexcept>

namespace vantage::coordinator {

wal::Encoder EncodeTick(std::int64_t k, int n, const TickInputs& in) {
  wal::Encoder e;
  e.Put(k).Put(static_cast<std::int32_t>(n));
  for (int i = 1; i <= n; ++i) {
    const auto st = in.at.find(i);
    const bool has = st != in.at.end();
    const dds::AgentStateData d = has ? st->second : dds::AgentStateData{};
    const core::Vec2 q = has ? d.p : in.hover.at(i);
    e.Put(static_cast<std::uint8_t>(has))
        .Put(q.x())
        .Put(q.y())
        .Put(d.diag_tick)
        .Put(d.u.x())
        .Put(d.u.y());
    e.Put(d.importance).Put(d.slack).Put(d.active).Put(static_cast<std::uint8_t>(d.relaxed));
  }
  e.Put(in.unsafe_steps);
  return e;
}

TickInputs DecodeTick(wal::Decoder& d, std::int64_t k, int n) {
  TickInputs in;
  for (int i = 1; i <= n; ++i) {
    dds::AgentStateData st;
    st.drone_id = i;
    st.tick = k;
    const bool has = d.Get<std::uint8_t>() != 0;
    st.p.x() = d.Get<double>();
    st.p.y() = d.Get<double>();
    st.diag_tick = d.Get<std::int64_t>();
    st.u.x() = d.Get<double>();
    st.u.y() = d.Get<double>();
    st.importance = d.Get<double>();
    st.slack = d.Get<double>();
    st.active = d.Get<std::uint32_t>();
    st.relaxed = d.Get<std::uint8_t>() != 0;
    if (has) {
      in.at[i] = st;
    } else {
      in.hover[i] = st.p;
    }
  }
  in.unsafe_steps = d.Get<std::int64_t>();
  return in;
}

wal::Encoder EncodeSnapshot(const std::string& mission_id, const FoldState& f,
                            const core::AngleAwareCoordinatorCore::State& st,
                            const nlohmann::json& recorder) {
  wal::Encoder e;
  e.PutString(mission_id).Put(f.next).Put(f.stop_tick).Put(f.first_tick_wall);
  e.PutVector(st.psi)
      .PutVector(st.ground)
      .PutVector(st.phi)
      .Put(st.phi_j)
      .Put(st.phi_below)
      .PutVector(st.probe);
  e.PutString(recorder.dump());
  e.Put(f.pending.tick)
      .Put(f.pending.t_s)
      .Put(f.pending.j)
      .Put(f.pending.share_5d)
      .Put(f.pending.unsafe_steps);
  for (const record::DroneRow& d : f.pending.drones) {
    e.Put(d.p.x())
        .Put(d.p.y())
        .Put(d.u.x())
        .Put(d.u.y())
        .Put(d.importance)
        .Put(d.slack)
        .Put(d.j_near);
    e.Put(d.active)
        .Put(static_cast<std::uint8_t>(d.relaxed))
        .Put(static_cast<std::uint8_t>(d.live));
  }
  for (std::size_t i = 0; i < f.last_p.size(); ++i) {
    e.Put(f.last_p[i].x()).Put(f.last_p[i].y()).Put(static_cast<std::uint8_t>(f.counted[i]));
  }
  e.Put(static_cast<std::uint64_t>(f.live.size()));
  for (const core::Peer& q : f.live)
    e.Put(static_cast<std::int32_t>(q.id)).Put(q.p.x()).Put(q.p.y());
  e.Put(static_cast<std::uint64_t>(f.out.terms.size()));
  for (const core::CoverageTerms& t : f.out.terms) {
    e.Put(t.xi1.x()).Put(t.xi1.y()).Put(t.xi2).Put(t.I).Put(static_cast<std::int32_t>(t.cells));
  }
  e.Put(static_cast<std::uint64_t>(f.camera_last.size()));
  for (const auto& q : f.camera_last) {
    e.Put(static_cast<std::uint8_t>(q.has_value())).Put(q ? q->x() : 0.0).Put(q ? q->y() : 0.0);
  }
  return e;
}

Snapshot DecodeSnapshot(const std::vector<std::uint8_t>& payload, const std::string& mission_id,
                        int n) {
  wal::Decoder d(payload);
  if (d.GetString() != mission_id) throw std::runtime_error("from another mission");
  Snapshot s;
  FoldState& f = s.fold;
  f.next = d.Get<std::int64_t>();
  f.stop_tick = d.Get<std::int64_t>();
  f.first_tick_wall = d.Get<double>();
  s.core.psi = d.GetVector<double>();
  s.core.ground = d.GetVector<double>();
  s.core.phi = d.GetVector<float>();
  s.core.phi_j = d.Get<double>();
  s.core.phi_below = d.Get<std::int64_t>();
  s.core.probe = d.GetVector<double>();
  s.recorder = nlohmann::json::parse(d.GetString());
  record::TickRow& row = f.pending;
  row.tick = d.Get<std::int64_t>();
  row.t_s = d.Get<double>();
  row.j = d.Get<double>();
  row.share_5d = d.Get<double>();
  row.unsafe_steps = d.Get<std::int64_t>();
  row.drones.resize(n);
  for (record::DroneRow& q : row.drones) {
    q.p.x() = d.Get<double>();
    q.p.y() = d.Get<double>();
    q.u.x() = d.Get<double>();
    q.u.y() = d.Get<double>();
    q.importance = d.Get<double>();
    q.slack = d.Get<double>();
    q.j_near = d.Get<double>();
    q.active = d.Get<std::uint32_t>();
    q.relaxed = d.Get<std::uint8_t>() != 0;
    q.live = d.Get<std::uint8_t>() != 0;
  }
  f.last_p.resize(n);
  f.counted.resize(n);
  for (int i = 0; i < n; ++i) {
    f.last_p[i].x() = d.Get<double>();
    f.last_p[i].y() = d.Get<double>();
    f.counted[i] = d.Get<std::uint8_t>() != 0;
  }
  f.live.resize(d.Get<std::uint64_t>());
  for (core::Peer& q : f.live) {
    q.id = d.Get<std::int32_t>();
    q.p.x() = d.Get<double>();
    q.p.y() = d.Get<double>();
  }
  f.out.terms.resize(d.Get<std::uint64_t>());
  for (core::CoverageTerms& t : f.out.terms) {
    t.xi1.x() = d.Get<double>();
    t.xi1.y() = d.Get<double>();
    t.xi2 = d.Get<double>();
    t.I = d.Get<double>();
    t.cells = d.Get<std::int32_t>();
  }
  const std::uint64_t cams = d.Get<std::uint64_t>();
  if (cams > 100000)
    throw std::runtime_error("a camera schedule of " + std::to_string(cams) + " drones");
  f.camera_last.resize(cams);
  for (auto& q : f.camera_last) {
    const bool has = d.Get<std::uint8_t>() != 0;
    const double x = d.Get<double>(), y = d.Get<double>();
    if (has) q = core::Vec2(x, y);
  }
  if (!d.done()) throw std::runtime_error("longer than its contents");
  return s;
}

bool Checkpointer::Ready() {
  if (!io_.valid()) return true;
  if (io_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  io_.get();  // rethrows what the last write met
  return true;
}

void Checkpointer::Write(wal::Encoder payload) {
  io_ = std::async(std::launch::async, [e = std::move(payload), path = path_]() {
    {
      wal::Writer w(path + ".tmp", true, UINT64_MAX,
                    true);  // synced before it replaces the old one
      w.Append(kWalSnapshot, e);
    }
    std::filesystem::rename(path + ".tmp", path);
  });
}

std::optional<Snapshot> Checkpointer::Read(const std::string& mission_id, int n) const {
  if (!std::filesystem::exists(path_)) return std::nullopt;
  const wal::ReadResult r = wal::ReadWal(path_);
  if (r.records.size() != 1 || r.records[0].type != kWalSnapshot)
    throw std::runtime_error("damaged");
  return DecodeSnapshot(r.records[0].payload, mission_id, n);
}

}  // namespace vantage::coordinator

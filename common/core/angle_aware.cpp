#include "common/core/angle_aware.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vantage::core {

Grid2D MakeFieldGrid(const AngleAwareSetup& setup) {
  return Grid2D(setup.controller.field_x, setup.controller.field_y, setup.field_cell_m,
                setup.field_cell_m);
}

CompressedImportance MakeInitialImportance(const AngleAwareSetup& setup) {
  const VirtualField field(setup.target, setup.altitude_m);
  const Grid2D grid = MakeFieldGrid(setup);
  std::int64_t outside = 0;
  std::vector<double> psi = CompressUniform(field, grid, 1.0, &outside);
  if (outside > 0) {
    std::ostringstream os;
    os << outside << " of the " << field.size()
       << " virtual-field cells are seen from positions zeta(q) outside the drone field; "
          "enlarge the field or shrink the target box or its angle ranges";
    throw std::invalid_argument(os.str());
  }
  return CompressedImportance(grid, std::move(psi), field.cell_volume());
}

double PatchRadius(const AngleAwareSetup& setup) {
  const double step = std::sqrt(2.0) * setup.controller.speed_limit_mps * setup.dt_s;
  return setup.controller.coverage.truncation_radius_m + step * 1.01 + 1e-9;
}

Vec2 StepKinematics(const Vec2& p, const Vec2& u, double speed_limit_mps, double dt_s) {
  Vec2 v = u.allFinite() ? u : Vec2::Zero();
  v.x() = std::clamp(v.x(), -speed_limit_mps, speed_limit_mps);
  v.y() = std::clamp(v.y(), -speed_limit_mps, speed_limit_mps);
  return p + v * dt_s;
}

void StepTracker(const VelocityTracker& t, const Vec2& u, double speed_limit_mps, double h, Vec2* p,
                 Vec2* v) {
  Vec2 s = u.allFinite() ? u : Vec2::Zero();
  s.x() = std::clamp(s.x(), -speed_limit_mps, speed_limit_mps);
  s.y() = std::clamp(s.y(), -speed_limit_mps, speed_limit_mps);
  const double share = t.tau_s > 0.0 ? -std::expm1(-h / t.tau_s) : 1.0;
  const double most = t.accel_limit_mps2 * h;
  Vec2 dv = (s - *v) * share;
  dv.x() = std::clamp(dv.x(), -most, most);
  dv.y() = std::clamp(dv.y(), -most, most);
  const Vec2 before = *v;
  *v += dv;
  *p += 0.5 * h * (before + *v);
}

int StepTeam(std::vector<Vec2>* p, std::vector<Vec2>* vel, const std::vector<Vec2>& u,
             double speed_limit_mps, double dt_s, const std::optional<VelocityTracker>& tracker,
             const Geofence& fence) {
  const std::size_t n = p->size();
  std::vector<Vec2> next(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!tracker) {
      next[i] = StepKinematics((*p)[i], u[i], speed_limit_mps, dt_s);
      continue;
    }
    next[i] = (*p)[i];
    for (int sub = 0; sub < kTrackerSubsteps; ++sub) {
      StepTracker(*tracker, u[i], speed_limit_mps, dt_s / kTrackerSubsteps, &next[i], &(*vel)[i]);
    }
  }
  const int refused = RefuseUnsafe(*p, &next, fence);
  if (tracker && fence.enforce) {
    for (std::size_t i = 0; i < n; ++i)
      if (next[i] == (*p)[i]) (*vel)[i] = Vec2::Zero();  // held by the filter: a hard stop
  }
  *p = std::move(next);
  return refused;
}

Geofence FenceOf(const AngleAwareSetup& setup) {
  return {setup.controller.field_x, setup.controller.field_y, setup.controller.d_ca_m,
          setup.safety_filter};
}

BarrierMargins LockstepMargins(const std::optional<VelocityTracker>& tracker,
                               double speed_limit_mps) {
  if (!tracker) return {};
  const double stop = speed_limit_mps * tracker->StoppingTime(speed_limit_mps);
  return {2.0 * std::sqrt(2.0) * stop, stop};
}

CompressedImportance MakeGroundImportance(const AngleAwareSetup& setup) {
  const VirtualField field(setup.target, setup.altitude_m);
  const Grid2D grid = MakeFieldGrid(setup);
  std::vector<double> psi(static_cast<std::size_t>(grid.size()), 0.0);
  const double weight = static_cast<double>(field.layers());
  for (int iy = 0; iy < field.ny(); ++iy) {
    const int row = grid.RowOf(field.CentreY(iy));
    for (int ix = 0; ix < field.nx(); ++ix) {
      const int col = grid.ColumnOf(field.CentreX(ix));
      if (row < 0 || col < 0) {
        throw std::invalid_argument("the target box reaches outside the drone field");
      }
      psi[grid.Index(col, row)] += weight;
    }
  }
  return CompressedImportance(grid, std::move(psi), field.cell_volume());
}

AngleAwareCoordinatorCore::AngleAwareCoordinatorCore(const AngleAwareSetup& setup,
                                                     std::span<const Vec3> angle_points)
    : setup_(setup),
      grid_(MakeFieldGrid(setup)),
      probe_(VirtualField(setup.target, setup.altitude_m), angle_points),
      patch_radius_(PatchRadius(setup)) {
  if (setup.exact_field) {
    phi_.emplace(VirtualField(setup.target, setup.altitude_m), 1.0f);
  } else {
    psi_.emplace(MakeInitialImportance(setup));
  }
  if (setup.angle_blind) ground_.emplace(MakeGroundImportance(setup));
  j0_ = J();
  if (setup.completion.enabled) {
    const CompressedImportance& f = ground_ ? *ground_ : *psi_;
    double total = 0.0;
    for (double v : f.psi()) total += v;
    worth_psi_ = setup.completion.worth_fraction * setup.completion.target_j_ratio * total /
                 static_cast<double>(grid_.size());
  }
}

bool AngleAwareCoordinatorCore::Complete() const {
  return setup_.completion.enabled && J() < setup_.completion.target_j_ratio * j0_;
}

std::optional<Vec2> AngleAwareCoordinatorCore::CompletionTarget(int id,
                                                                std::span<const Peer> live) const {
  if (!setup_.completion.enabled || phi_) return std::nullopt;
  const CompressedImportance& f = ground_ ? *ground_ : *psi_;
  Vec2 p = Vec2::Zero();
  for (const Peer& d : live)
    if (d.id == id) p = d.p;
  double best_own = std::numeric_limits<double>::infinity(), best_any = best_own;
  std::optional<Vec2> own, any;
  for (int iy = 0; iy < grid_.ny(); ++iy) {
    for (int ix = 0; ix < grid_.nx(); ++ix) {
      if (!(f.psi()[grid_.Index(ix, iy)] > worth_psi_)) continue;
      const Vec2 chi = grid_.Centre(ix, iy);
      const double d2 = (chi - p).squaredNorm();
      if (d2 < best_any) {
        best_any = d2;
        any = chi;
      }
      if (d2 < best_own && InVoronoiSet(id, p, live, chi)) {
        best_own = d2;
        own = chi;
      }
    }
  }
  return own ? own : any;
}

AngleAwareCoordinatorCore::State AngleAwareCoordinatorCore::SaveState() const {
  State st;
  if (psi_) st.psi.assign(psi_->psi().begin(), psi_->psi().end());
  if (ground_) st.ground.assign(ground_->psi().begin(), ground_->psi().end());
  if (phi_) {
    st.phi.assign(phi_->values().begin(), phi_->values().end());
    st.phi_j = phi_->J();
    st.phi_below = phi_->below_count();
  }
  st.probe.assign(probe_.values().begin(), probe_.values().end());
  return st;
}

void AngleAwareCoordinatorCore::RestoreState(State state) {
  auto fits = [](bool has, std::size_t size, const char* what) {
    if (has != (size > 0))
      throw std::invalid_argument(std::string("checkpoint: ") + what +
                                  " does not fit this mission");
  };
  fits(psi_.has_value(), state.psi.size(), "the compressed field");
  fits(ground_.has_value(), state.ground.size(), "the ground field");
  fits(phi_.has_value(), state.phi.size(), "the exact field");
  if (psi_) psi_->Restore(std::move(state.psi));
  if (ground_) ground_->Restore(std::move(state.ground));
  if (phi_) phi_->Restore(std::move(state.phi), state.phi_j, state.phi_below);
  probe_.Restore(std::move(state.probe));
}

double AngleAwareCoordinatorCore::J() const { return phi_ ? phi_->J() : psi_->J(); }

PsiPatch AngleAwareCoordinatorCore::PatchAround(const Vec2& centre, double extra_m) const {
  const CompressedImportance& control = ground_ ? *ground_ : *psi_;
  return control.Cut(grid_.WindowAround(centre, patch_radius_ + extra_m));
}

void AngleAwareCoordinatorCore::Tick(std::span<const Peer> live, CoordinatorTick* out,
                                     double interval_s) {
  const CoverageParams& c = setup_.controller.coverage;
  cameras_.clear();
  for (const Peer& d : live) cameras_.push_back(d.p);
  out->terms.clear();
  out->j_near.clear();
  if (phi_) {
    phi_->Step(live, c, interval_s, sends_terms() ? &out->terms : nullptr, &out->j_near);
  } else {
    for (const Vec2& p : cameras_) out->j_near.push_back(psi_->SumWithin(p, 2.0 * c.sigma_m));
    psi_->Fold(cameras_, c.sigma_m, c.delta, interval_s);
  }
  if (ground_) ground_->Fold(cameras_, c.sigma_m, c.delta, interval_s);
  probe_.Fold(cameras_, c.sigma_m, c.delta, interval_s);
}

std::vector<double> AngleAwareCoordinatorCore::PsiSnapshot() const {
  if (phi_) return phi_->Compress(grid_);
  return std::vector<double>(psi_->psi().begin(), psi_->psi().end());
}

double AngleAwareCoordinatorCore::Share5dBelow() const {
  if (!phi_) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(phi_->below_count()) / static_cast<double>(phi_->size());
}

Vec2 CompletionNominal(const Vec2& p, const Vec2& target, double speed_limit_mps, double dt_s) {
  const Vec2 d = target - p;
  const double dist = d.norm();
  if (!(dist > 0.0)) return Vec2::Zero();
  return d / dist * std::min(speed_limit_mps, dist / dt_s);
}

AngleAwareAgentCore::AngleAwareAgentCore(const AngleAwareSetup& setup, int id)
    : id_(id),
      grid_(MakeFieldGrid(setup)),
      params_(setup.controller),
      base_d_ca_m_(setup.controller.d_ca_m),
      base_field_x_(setup.controller.field_x),
      base_field_y_(setup.controller.field_y),
      completion_(setup.completion),
      dt_s_(setup.dt_s) {
  params_.coverage.cell_volume = VirtualField(setup.target, setup.altitude_m).cell_volume();
}

void AngleAwareAgentCore::set_delay_margins(double collision_m, double fence_m) {
  params_.d_ca_m = base_d_ca_m_ + collision_m;
  // Each side moves in by fence_m, never past the field's middle.
  auto shrink = [&](const Interval& f) {
    const double m = std::min(std::max(0.0, fence_m), 0.5 * f.length());
    return Interval{f.lo + m, f.hi - m};
  };
  params_.field_x = shrink(base_field_x_);
  params_.field_y = shrink(base_field_y_);
}

ControlResult AngleAwareAgentCore::Step(const Vec2& p, std::span<const Peer> peers,
                                        std::span<const Vec2> obstacles, const PsiView& psi,
                                        const std::optional<Vec2>& completion_target) {
  const auto terms = ComputeCoverageTerms(grid_, psi, id_, p, peers, params_.coverage, &scratch_);
  if (!terms) {
    ControlResult out;
    out.patch_missing = true;
    return out;
  }
  // Completion mode: nothing worth staying for here (I_i < γ) → head for the target.
  Vec2 u_nom = Vec2::Zero();
  if (completion_.enabled && completion_target && terms->I < params_.coverage.gamma) {
    u_nom = CompletionNominal(p, *completion_target, params_.speed_limit_mps, dt_s_);
  }
  return SolveControl(*terms, p, obstacles, params_, u_nom);
}

ControlResult AngleAwareAgentCore::StepWithTerms(const Vec2& p, std::span<const Vec2> obstacles,
                                                 const CoverageTerms& terms) const {
  return SolveControl(terms, p, obstacles, params_, Vec2::Zero());
}

}  // namespace vantage::core

#include "common/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "common/file_io.hpp"
#include "common/run_record.hpp"
#include "common/terrain_io.hpp"

namespace vantage::config {

const char* ToString(Mission m) { return m == Mission::kCao ? "cao" : "angle_aware"; }
namespace {

std::string Show(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "(empty)";
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}

// A value as YAML flow text: what the effective scenario holds.
void SetFlow(YAML::Node node) {
  if (node.IsSequence() || node.IsMap()) node.SetStyle(YAML::EmitterStyle::Flow);
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) SetFlow(node[i]);
  } else if (node.IsMap()) {
    for (auto kv : node) SetFlow(kv.second);
  }
}
std::string FlowOf(const YAML::Node& node) {
  YAML::Node copy = YAML::Clone(node);  // the caller's tree keeps its style
  SetFlow(copy);
  YAML::Emitter e;
  e << YAML::Flow << copy;
  return e.c_str();
}
// A default number with the fewest digits that read back exactly, as the run record writes
// numbers (pi/30 is written 0.10471975511965977).
using record::Exact;
std::string StrText(const std::string& v) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << v;
  const std::string quoted = e.c_str();
  // Plain where YAML reads it back as the same string, quoted otherwise ("", "yes", "1").
  try {
    const YAML::Node back = YAML::Load(v);
    if (!v.empty() && back.IsScalar() && back.Scalar() == v && back.Tag() == "?" &&
        v.find_first_of(":#{}[],&*!|>'\"%@`") == std::string::npos) {
      double d = 0.0;
      if (!ParseNumberOrPi(v, &d) && v != "true" && v != "false" && v != "yes" && v != "no" &&
          v != "null" && v != "~") {
        return v;
      }
    }
  } catch (const YAML::Exception&) {
  }
  return quoted;
}
std::string ListText(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

// Reads typed values out of the tree and remembers every key it was asked about, so that
// anything left over is an unknown key.
class Reader {
 public:
  Reader(const YAML::Node& root, std::string source)
      : root_(std::move(root)), source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& key, const YAML::Node& value,
                         const std::string& why) const {
    throw ScenarioError(source_ + ": " + key + ": " + Show(value) + ": " + why);
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& why) const {
    throw ScenarioError(source_ + ": " + key + ": " + value + ": " + why);
  }

  /// A key's raw node, recorded with `default_text` (its default as YAML flow text).
  YAML::Node Raw(const std::string& key, const std::string& default_text) {
    const YAML::Node n = Get(key);
    Record(key, n, default_text);
    return n;
  }

  /// A key's node without reading it (it stays unknown unless read): for a key that belongs to
  /// another mission, to say so instead of "unknown key".
  YAML::Node Peek(const std::string& key) const {
    std::vector<std::string> parts;
    std::stringstream ss(key);
    std::string part;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    YAML::Node n = YAML::Clone(root_);
    for (const std::string& p : parts) {
      if (!n.IsMap() || !n[p]) return YAML::Node(YAML::NodeType::Undefined);
      n.reset(n[p]);  // (operator= would write into the tree)
    }
    return n;
  }

  /// Every key read, in schema order.
  std::vector<KeyValue> Keys() const {
    std::vector<KeyValue> out;
    for (const KeyDoc& d : ScenarioSchema()) {
      const auto it = std::find_if(read_.begin(), read_.end(),
                                   [&](const KeyValue& k) { return k.key == d.key; });
      if (it != read_.end()) out.push_back(*it);
    }
    return out;
  }

  double Number(const std::string& key, double fallback) {
    const YAML::Node n = Raw(key, Exact(fallback));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    return ToNumber(key, n);
  }

 private:
  YAML::Node Get(const std::string& key) {
    if (FindKeyDoc(key) == nullptr) {
      throw std::logic_error("scenario key " + key +
                             " has no line in the schema (common/scenario_schema.cpp)");
    }
    known_.insert(key);
    std::vector<std::string> parts;
    std::stringstream ss(key);
    std::string part;
    while (std::getline(ss, part, '.')) parts.push_back(part);
    return Lookup(root_, parts, 0, "");
  }

  void Record(const std::string& key, const YAML::Node& n, const std::string& default_text) {
    if (std::any_of(read_.begin(), read_.end(), [&](const KeyValue& k) { return k.key == key; }))
      return;
    KeyValue kv;
    kv.key = key;
    kv.default_value = default_text;
    kv.given = n.IsDefined() && !n.IsNull();
    kv.value = kv.given ? FlowOf(n) : default_text;
    read_.push_back(std::move(kv));
  }

 public:
  double ToNumber(const std::string& key, const YAML::Node& n) const {
    if (!n.IsScalar()) Fail(key, n, "must be a number");
    double v = 0.0;
    if (!ParseNumberOrPi(n.Scalar(), &v)) Fail(key, n, "must be a number (or a multiple of pi)");
    if (!std::isfinite(v)) Fail(key, n, "must be finite");
    return v;
  }

  /// An integer in [lo, hi]: checked before any narrowing, so 4294967336 is refused, not 40.
  std::int64_t Integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi, const std::string& why = "") {
    const YAML::Node n = Raw(key, std::to_string(fallback));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) Fail(key, n, "must be an integer");
    static const std::regex kInt(R"(^[+-]?[0-9]+$)");
    if (!std::regex_match(n.Scalar(), kInt)) Fail(key, n, "must be an integer");
    std::int64_t v = 0;
    try {
      v = std::stoll(n.Scalar());
    } catch (const std::exception&) {
      Fail(key, n,
           "must be " + std::to_string(lo) + ".." + std::to_string(hi) +
               (why.empty() ? "" : " (" + why + ")"));
    }
    if (v < lo || v > hi) {
      Fail(key, n,
           "must be " + std::to_string(lo) + ".." + std::to_string(hi) +
               (why.empty() ? "" : " (" + why + ")"));
    }
    return v;
  }
  int Int(const std::string& key, int fallback, int lo, int hi, const std::string& why = "") {
    return static_cast<int>(Integer(key, fallback, lo, hi, why));
  }

  /// A time-out or period in seconds: > 0 and at most kMaxSeconds, so that no deadline
  /// computed from it overflows a clock.
  /// A time-out or a period: at least `least` (1 ms unless given; a value such as 1e-300 is a
  /// slip that would only fail once the mission runs), at most a day.
  double Seconds(const std::string& key, double fallback, double least = 1e-3) {
    const double v = Number(key, fallback);
    if (!(v >= least && v <= kMaxSeconds)) {
      Fail(key, Fmt(v),
           "must be >= " + Fmt(least) + " and <= " + Fmt(kMaxSeconds) + " s (one day)");
    }
    return v;
  }

  bool Bool(const std::string& key, bool fallback) {
    const YAML::Node n = Raw(key, fallback ? "true" : "false");
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) Fail(key, n, "must be true or false");
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
    Fail(key, n, "must be true or false");
  }

  std::string String(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) {
    const YAML::Node n = Raw(key, StrText(fallback));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsScalar()) Fail(key, n, "must be a string");
    if (!allowed.empty() &&
        std::find(allowed.begin(), allowed.end(), n.Scalar()) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(key, n, "must be one of: " + list);
    }
    return n.Scalar();
  }

  core::Interval Range(const std::string& key, core::Interval fallback) {
    const YAML::Node n = Raw(key, ListText({Exact(fallback.lo), Exact(fallback.hi)}));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsSequence() || n.size() != 2) Fail(key, n, "must be a list [low, high]");
    const core::Interval r{ToNumber(key, n[0]), ToNumber(key, n[1])};
    if (!(r.lo < r.hi)) Fail(key, n, "low must be below high");
    return r;
  }

  std::vector<double> NumberList(const std::string& key, std::vector<double> fallback) {
    std::vector<std::string> text;
    for (double v : fallback) text.push_back(Exact(v));
    const YAML::Node n = Raw(key, ListText(text));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsSequence()) Fail(key, n, "must be a list of numbers");
    CheckLength(key, n);
    std::vector<double> out;
    for (const auto& item : n) out.push_back(ToNumber(key, item));
    return out;
  }

  std::vector<core::Vec2> PointList(const std::string& key, std::vector<core::Vec2> fallback) {
    std::vector<std::string> text;
    for (const core::Vec2& p : fallback) text.push_back(ListText({Exact(p.x()), Exact(p.y())}));
    const YAML::Node n = Raw(key, ListText(text));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsSequence()) Fail(key, n, "must be a list of [x, y] points");
    CheckLength(key, n);
    std::vector<core::Vec2> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string item_key = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || n[i].size() != 2) Fail(item_key, n[i], "must be a point [x, y]");
      out.emplace_back(ToNumber(item_key, n[i][0]), ToNumber(item_key, n[i][1]));
    }
    return out;
  }

  std::vector<core::Vec3> Point3List(const std::string& key, std::vector<core::Vec3> fallback) {
    std::vector<std::string> text;
    for (const core::Vec3& p : fallback)
      text.push_back(ListText({Exact(p.x()), Exact(p.y()), Exact(p.z())}));
    const YAML::Node n = Raw(key, ListText(text));
    if (!n.IsDefined() || n.IsNull()) return fallback;
    if (!n.IsSequence()) Fail(key, n, "must be a list of [x, y, z] points");
    CheckLength(key, n);
    std::vector<core::Vec3> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string item_key = key + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || n[i].size() != 3) Fail(item_key, n[i], "must be a point [x, y, z]");
      out.emplace_back(ToNumber(item_key, n[i][0]), ToNumber(item_key, n[i][1]),
                       ToNumber(item_key, n[i][2]));
    }
    return out;
  }

  void CheckLength(const std::string& key, const YAML::Node& n) const {
    if (n.size() > kMaxListLength) {
      Fail(key, std::to_string(n.size()) + " entries", "at most " + std::to_string(kMaxListLength));
    }
  }

  // Every key present in the file must have been asked for.
  void RejectUnknown() const { Walk(root_, ""); }

  const std::string& source() const { return source_; }

 private:
  // Const access only: a non-const operator[] of yaml-cpp inserts keys, and operator= on a
  // node rebinds the tree it came from.
  YAML::Node Lookup(const YAML::Node& node, const std::vector<std::string>& parts, std::size_t i,
                    const std::string& prefix) {
    if (i == parts.size()) return node;
    if (!node.IsDefined() || node.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    if (!node.IsMap()) Fail(prefix.empty() ? "(top level)" : prefix, node, "must be a mapping");
    const std::string next = prefix.empty() ? parts[i] : prefix + "." + parts[i];
    known_.insert(next);
    const YAML::Node child = node[parts[i]];
    return Lookup(child, parts, i + 1, next);
  }

  void Walk(const YAML::Node& node, const std::string& prefix) const {
    if (!node.IsMap()) {
      if (prefix.empty() && node.IsDefined() && !node.IsNull()) {
        Fail("(top level)", node, "a scenario must be a mapping of sections");
      }
      return;
    }
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        Fail(prefix.empty() ? "(top level)" : prefix, kv.first, "keys must be strings");
      const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
      if (!known_.count(key)) {
        std::string near;
        for (const auto& k : known_) {
          const auto dot = k.rfind('.');
          const std::string parent = dot == std::string::npos ? "" : k.substr(0, dot);
          if (parent == prefix)
            near += (near.empty() ? "" : ", ") + k.substr(dot == std::string::npos ? 0 : dot + 1);
        }
        Fail(key, kv.second,
             "unknown key" + (near.empty() ? std::string() : " (known here: " + near + ")"));
      }
      // Leaves whose value is itself a mapping are walked only if the schema has children.
      if (kv.second.IsMap()) Walk(kv.second, key);
    }
  }

  const YAML::Node root_;
  std::string source_;
  std::set<std::string> known_;
  std::vector<KeyValue> read_;
};

// What YAML::Load would build, checked on the parser's events first (no tree is built): one
// document only (a second would be ignored), no aliases (a self-referencing one builds a cyclic
// tree that crashed the loader; a nested "billion laughs" one takes minutes and gigabytes to
// expand), a bounded number of nodes, and UTF-8 text (yaml-cpp would also read UTF-16/32 by
// their byte-order marks; vantage decides for UTF-8 only, so that a file reads the same
// everywhere). Returns whether the document's root is an explicit null (`~`).
bool ScanYaml(const std::string& text, const std::string& source) {
  auto starts = [&](std::string_view bom) { return text.compare(0, bom.size(), bom) == 0; };
  if (starts(std::string_view("\x00\x00\xfe\xff", 4)) ||
      starts(std::string_view("\xff\xfe\x00\x00", 4)) || starts("\xfe\xff") || starts("\xff\xfe") ||
      text.find('\0') != std::string::npos) {
    throw ScenarioError(
        source + ": not UTF-8 text (UTF-16 or UTF-32, or NUL bytes): save the scenario as UTF-8");
  }
  struct Scan : YAML::EventHandler {
    std::string source;
    int depth = 0;
    std::size_t nodes = 0;
    bool null_root = false;
    void Node(const YAML::Mark& m) {
      if (++nodes > 200'000) {
        throw ScenarioError(source + ": line " + std::to_string(m.line + 1) +
                            ": more than 200000 YAML nodes");
      }
    }
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark& m, YAML::anchor_t) override {
      Node(m);
      if (depth == 0) null_root = true;
    }
    void OnAlias(const YAML::Mark& m, YAML::anchor_t) override {
      throw ScenarioError(
          source + ": line " + std::to_string(m.line + 1) +
          ": a YAML alias (*name): scenarios take no anchors and aliases; write the value out");
    }
    void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  const std::string&) override {
      Node(m);
    }
    void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                         YAML::EmitterStyle::value) override {
      Node(m);
      ++depth;
    }
    void OnSequenceEnd() override { --depth; }
    void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                    YAML::EmitterStyle::value) override {
      Node(m);
      ++depth;
    }
    void OnMapEnd() override { --depth; }
  } scan;
  scan.source = source;
  std::stringstream in(text);
  try {
    YAML::Parser parser(in);
    if (parser.HandleNextDocument(scan)) {
      Scan second;
      second.source = source;
      if (parser.HandleNextDocument(second)) {
        throw ScenarioError(source +
                            ": a second YAML document (after '---'): a scenario is one document");
      }
    }
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": line " + std::to_string(e.mark.line + 1) +
                        ": not valid YAML: " + e.msg);
  }
  return scan.null_root;
}

void ApplyOverride(YAML::Node& root, const std::string& source, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError(source + ": override '" + assignment + "': must be KEY=VALUE");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (text.find_first_not_of(" \t") == std::string::npos) {
    // `--set K=` is a slip (a shell variable that was empty), not a request for the default.
    throw ScenarioError(source + ": override '" + assignment +
                        "': no value after '=' (the default: leave the key out)");
  }
  ScanYaml(text, source + ": " + key);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": " + key + ": " + text + ": not valid YAML (" + e.msg + ")");
  }
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) {
    if (part.empty())
      throw ScenarioError(source + ": override '" + assignment + "': empty key part");
    parts.push_back(part);
  }
  // Walk with reset() so that assignment never rebinds shared nodes.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = chain.back()[parts[i]];
    if (!child.IsDefined() || child.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child.reset(chain.back()[parts[i]]);
    } else if (!child.IsMap()) {
      throw ScenarioError(source + ": " + key + ": " + text + ": " + parts[i] +
                          " is not a section");
    }
    chain.push_back(child);
  }
  chain.back()[parts.back()] = value;
}

std::string DirOf(const std::string& source) {
  const auto slash = source.rfind('/');
  return slash == std::string::npos ? "." : source.substr(0, slash);
}

// network: {loss, seed, topics, latency_ms, jitter_ms} — the same keys in both missions (the cao
// mission refuses loss: it repairs none).
NetworkSpec ReadNetwork(Reader& r) {
  NetworkSpec n;
  n.loss = r.Number("network.loss", 0.0);
  if (!(n.loss >= 0.0 && n.loss <= 0.5)) {
    r.Fail("network.loss", Fmt(n.loss), "must be in [0, 0.5] (a share of samples lost)");
  }
  n.seed = static_cast<std::uint64_t>(
      r.Integer("network.seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  n.latency_ms = r.Number("network.latency_ms", 0.0);
  if (!(n.latency_ms >= 0.0 && n.latency_ms <= 10000.0)) {
    r.Fail("network.latency_ms", Fmt(n.latency_ms),
           "must be in [0, 10000] (ms a sample is held on receipt)");
  }
  n.jitter_ms = r.Number("network.jitter_ms", 0.0);
  if (!(n.jitter_ms >= 0.0 && n.jitter_ms <= 10000.0)) {
    r.Fail("network.jitter_ms", Fmt(n.jitter_ms),
           "must be in [0, 10000] (ms added at random to the latency)");
  }
  static const std::vector<std::string> kTopics = {
      "mission",          "clock",          "pose",        "agent_state", "velocity_cmd",
      "importance_patch", "coverage_terms", "observation", "waypoint",    "importance_map",
      "metrics"};
  const YAML::Node t = r.Raw("network.topics", "[]");
  if (t.IsDefined() && !t.IsNull()) {
    if (!t.IsSequence())
      r.Fail("network.topics", t, "must be a list of topic names, e.g. [pose, velocity_cmd]");
    r.CheckLength("network.topics", t);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string key = "network.topics[" + std::to_string(i) + "]";
      if (!t[i].IsScalar() ||
          std::find(kTopics.begin(), kTopics.end(), t[i].Scalar()) == kTopics.end()) {
        std::string list;
        for (const auto& k : kTopics) list += (list.empty() ? "" : ", ") + k;
        r.Fail(key, t[i], "must be one of: " + list);
      }
      n.topics.push_back(t[i].Scalar());
    }
  }
  return n;
}

// mission: cao — Renzaglia et al. 2012. Keys of the angle-aware mission are unknown here.
// faults: a list of {at_s: T, kill|restart: TARGET} (see FaultSpec); in the cao mission
// {at_iteration: N, ...}: its clock counts CAO iterations, and a key named _s holds seconds.
std::vector<FaultSpec> ReadFaults(Reader& r, int drones, bool cao) {
  const std::string when = cao ? "at_iteration" : "at_s";
  const std::string other = cao ? "at_s" : "at_iteration";
  const std::string shape = "{" + when + ": " + (cao ? "N" : "T") + ", kill: TARGET} or {" + when +
                            ": " + (cao ? "N" : "T") + ", restart: TARGET}";
  const YAML::Node n = r.Raw("faults", "[]");
  std::vector<FaultSpec> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) r.Fail("faults", n, "must be a list of " + shape);
  r.CheckLength("faults", n);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string key = "faults[" + std::to_string(i) + "]";
    const YAML::Node item = n[i];
    if (!item.IsMap()) r.Fail(key, item, "must be a mapping " + shape);
    FaultSpec f;
    int actions = 0;
    bool has_time = false;
    for (const auto& kv : item) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      if (k == when) {
        if (has_time) r.Fail(key + "." + when, kv.second, "given twice");
        f.at_s = r.ToNumber(key + "." + when, kv.second);
        if (!(f.at_s >= 0.0)) r.Fail(key + "." + when, kv.second, "must be >= 0");
        has_time = true;
      } else if (k == other) {
        r.Fail(key + "." + k, kv.second,
               cao ? "the cao mission's clock counts CAO iterations: use at_iteration"
                   : "the angle-aware mission's clock is mission time in seconds: use at_s");
      } else if (k == "kill" || k == "restart") {
        ++actions;
        f.action = k == "kill" ? FaultSpec::Action::kKill : FaultSpec::Action::kRestart;
        if (!kv.second.IsScalar())
          r.Fail(key + "." + k, kv.second, "must be 'agent N', 'coordinator' or 'simulator'");
        const std::string why = ParseFaultTarget(kv.second.Scalar(), drones, &f);
        if (!why.empty()) r.Fail(key + "." + k, kv.second, why);
      } else if (k == "lose_records" || k == "torn_bytes") {
        const double v = r.ToNumber(key + "." + k, kv.second);
        if (!(v >= 0.0 && v <= 1e6 && v == std::floor(v)))
          r.Fail(key + "." + k, kv.second, "must be a whole number in [0, 1000000]");
        (k == "lose_records" ? f.lose_records : f.torn_bytes) = static_cast<int>(v);
      } else {
        r.Fail(key + "." + k, kv.second,
               "unknown key (known here: " + when + ", kill, restart, lose_records, torn_bytes)");
      }
    }
    if (!has_time)
      r.Fail(
          key, item,
          cao ? "needs at_iteration (the CAO iteration)" : "needs at_s (mission time in seconds)");
    if (actions != 1) r.Fail(key, item, "needs exactly one of kill or restart");
    if (f.action == FaultSpec::Action::kRestart && f.process != "agent") {
      r.Fail(key + ".restart", f.process,
             "only an agent is restarted on request (a killed " + f.process +
                 " is restarted by the launcher at once)");
    }
    if ((f.lose_records > 0 || f.torn_bytes > 0) &&
        !(f.action == FaultSpec::Action::kKill && f.process != "agent")) {
      r.Fail(key + (f.lose_records > 0 ? ".lose_records" : ".torn_bytes"), f.target(),
             "a lost log tail goes with a kill of the coordinator or the simulator (an agent keeps "
             "no log)");
    }
    if (f.torn_bytes > 0 && f.lose_records == 0) {
      r.Fail(key + ".torn_bytes", std::to_string(f.torn_bytes),
             "needs lose_records >= 1 (the record it tears)");
    }
    out.push_back(f);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const FaultSpec& a, const FaultSpec& b) { return a.at_s < b.at_s; });
  return out;
}

// time.rate, physics_hz, pose_hz, (patch_hz,) command_timeout_s: the same keys in both missions
// (real time only; read and checked in lockstep too). `dt_s`: the agents' control period.
void ReadRealTime(Reader& r, double dt_s, const char* dt_key, bool patches, RealTimeSpec* out) {
  RealTimeSpec& rt = *out;
  rt.rate = r.Number("time.rate", rt.rate);
  if (!(rt.rate >= 1e-3 && rt.rate <= 100.0))
    r.Fail("time.rate", Fmt(rt.rate), "must be in [0.001, 100]");
  rt.physics_hz = r.Number("time.physics_hz", rt.physics_hz);
  if (!(rt.physics_hz > 0.0 && rt.physics_hz <= 5000.0)) {
    r.Fail("time.physics_hz", Fmt(rt.physics_hz), "must be in (0, 5000]");
  }
  rt.pose_hz = r.Number("time.pose_hz", rt.pose_hz);
  if (!(rt.pose_hz > 0.0 && rt.pose_hz <= rt.physics_hz) ||
      std::abs(rt.physics_hz / rt.pose_hz - std::round(rt.physics_hz / rt.pose_hz)) >
          1e-9 * rt.physics_hz) {
    r.Fail("time.pose_hz", Fmt(rt.pose_hz),
           "must divide time.physics_hz = " + Fmt(rt.physics_hz) +
               " (poses go out every n-th physics step)");
  }
  if (patches) {
    rt.patch_hz = r.Number("time.patch_hz", rt.patch_hz);
    if (!(rt.patch_hz > 0.0 && rt.patch_hz <= 1000.0))
      r.Fail("time.patch_hz", Fmt(rt.patch_hz), "must be in (0, 1000]");
  }
  rt.command_timeout_s = r.Number("time.command_timeout_s", rt.command_timeout_s);
  if (!(rt.command_timeout_s > dt_s)) {
    r.Fail("time.command_timeout_s", Fmt(rt.command_timeout_s),
           "must exceed " + std::string(dt_key) + " = " + Fmt(dt_s) +
               " (the agents command once per dt)");
  }
}

Scenario BuildCao(Reader& r, Scenario s) {
  s.domain_id = r.Int("dds.domain", 42, 0, 232);
  CaoSetup& c = s.cao;
  core::TerrainSpec& t = c.terrain;
  const std::string kind = r.String("terrain.kind", "flat_boxes",
                                    {"flat_boxes", "uneven_boxes", "hills", "fractal", "file"});
  t.kind = kind == "uneven_boxes" ? core::TerrainSpec::Kind::kUnevenBoxes
           : kind == "hills"      ? core::TerrainSpec::Kind::kHills
           : kind == "fractal"    ? core::TerrainSpec::Kind::kFractal
                                  : core::TerrainSpec::Kind::kFlatBoxes;
  // Columns are the box terrains themselves; hills and files are relief sampled at the centres.
  const bool boxes = kind == "flat_boxes" || kind == "uneven_boxes";
  t.surface = r.String("terrain.surface", boxes ? "columns" : "triangles",
                       {"columns", "triangles"}) == "columns"
                  ? core::SurfaceModel::kColumns
                  : core::SurfaceModel::kTriangles;
  c.terrain_file = r.String("terrain.file", "");
  const bool file = kind == "file";
  const bool pgm = file && terrain_io::FormatOf(c.terrain_file) == terrain_io::FileFormat::kPgm;
  if (file) {
    // A georeferenced file brings its extent and cell size: unset (~) they are the file's, given
    // they must match it (CaoTerrain checks). A PGM has no georeferencing: its cell size is
    // terrain.cell_m and its south-west corner terrain.x_m / y_m's low ends.
    auto given = [&](const std::string& key, const std::string& fallback) {
      const YAML::Node n = r.Raw(key, fallback);
      return n.IsDefined() && !n.IsNull();
    };
    if (given("terrain.x_m", "~")) c.file_x = r.Range("terrain.x_m", {});
    if (given("terrain.y_m", "~")) c.file_y = r.Range("terrain.y_m", {});
    if (given("terrain.cell_m", pgm ? "0.1" : "~") || pgm)
      c.file_cell_m = r.Number("terrain.cell_m", 0.1);
    if (c.file_cell_m && !(*c.file_cell_m > 0.0))
      r.Fail("terrain.cell_m", Fmt(*c.file_cell_m), "must be > 0");
  }
  c.fill_nodata = r.String("terrain.nodata", "refuse", {"refuse", "fill"}) == "fill";
  t.x = r.Range("terrain.x_m", {0.0, 10.0});
  t.y = r.Range("terrain.y_m", {0.0, 10.0});
  t.cell_m = r.Number("terrain.cell_m", 0.1);
  if (!(t.cell_m > 0.0)) r.Fail("terrain.cell_m", Fmt(t.cell_m), "must be > 0");
  t.obstacles = r.Int("terrain.obstacles", 7, 0, 10000);
  t.height_m = r.Number("terrain.height_m", 1.0);
  if (!(t.height_m > 0.0)) r.Fail("terrain.height_m", Fmt(t.height_m), "must be > 0");
  t.min_size_m = r.Number("terrain.min_size_m", 0.5);
  t.max_size_m = r.Number("terrain.max_size_m", 1.5);
  if (!(t.min_size_m > 0.0 && t.max_size_m >= t.min_size_m)) {
    r.Fail("terrain.min_size_m", Fmt(t.min_size_m),
           "sizes must be > 0 with min_size_m <= max_size_m");
  }
  if (kind == "fractal" && t.min_size_m < t.cell_m) {
    r.Fail("terrain.min_size_m", Fmt(t.min_size_m),
           "fractal features must be at least terrain.cell_m (" + Fmt(t.cell_m) + ")");
  }
  if (kind == "fractal" && t.max_size_m > 65536 * t.min_size_m) {
    r.Fail("terrain.max_size_m", Fmt(t.max_size_m),
           "at most 2^16 × terrain.min_size_m (16 octaves)");
  }
  t.seed = static_cast<std::uint64_t>(
      r.Integer("terrain.seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  c.pgm_metres_per_unit = r.Number("terrain.pgm_metres_per_unit", 0.001);
  if (!(c.pgm_metres_per_unit > 0.0))
    r.Fail("terrain.pgm_metres_per_unit", Fmt(c.pgm_metres_per_unit), "must be > 0");
  if (kind == "file") {
    if (c.terrain_file.empty())
      r.Fail("terrain.file", "(empty)",
             "terrain.kind: file needs terrain.file (.asc, .pgm, or a GeoTIFF or other raster GDAL "
             "reads)");
    // Relative to the scenario file, stored absolute in the effective scenario (LoadScenarioText),
    // so a process reading the run directory's copy finds the same file.
    if (c.terrain_file[0] != '/') c.terrain_file = DirOf(r.source()) + "/" + c.terrain_file;
    std::error_code ec;
    const auto abs = std::filesystem::absolute(c.terrain_file, ec);
    if (!ec) c.terrain_file = abs.lexically_normal().string();
  } else {
    std::int64_t cells = 0;
    try {
      cells = static_cast<std::int64_t>(core::WholeCells(t.x.length(), t.cell_m, "terrain.x_m")) *
              core::WholeCells(t.y.length(), t.cell_m, "terrain.y_m");
    } catch (const std::invalid_argument& e) {
      r.Fail("terrain.cell_m", Fmt(t.cell_m), e.what());
    }
    if (cells > kMaxTerrainCells) {
      r.Fail("terrain.cell_m", Fmt(t.cell_m),
             "gives " + std::to_string(cells) + " terrain cells; at most " +
                 std::to_string(kMaxTerrainCells));
    }
  }
  c.starts = r.Point3List("robots.start",
                          {{0.18, 0.2, 0.6}, {0.19, 0.2, 0.6}, {0.2, 0.2, 0.6}, {0.21, 0.2, 0.6}});
  if (c.starts.empty()) r.Fail("robots.start", "[]", "need at least one robot");
  if (c.starts.size() > 200)
    r.Fail("robots.start", std::to_string(c.starts.size()) + " robots", "at most 200");
  c.constraints.z_max = r.Number("constraints.z_max_m", 1.0);
  c.constraints.d = r.Number("constraints.d_m", 0.1);
  c.constraints.d_r = r.Number("constraints.d_r_m", 0.1);
  if (!(c.constraints.d >= 0.0)) r.Fail("constraints.d_m", Fmt(c.constraints.d), "must be >= 0");
  if (!(c.constraints.d_r >= 0.0))
    r.Fail("constraints.d_r_m", Fmt(c.constraints.d_r), "must be >= 0");
  const double agl = r.Number("constraints.z_max_above_ground_m", 0.0);
  if (!(agl >= 0.0))
    r.Fail("constraints.z_max_above_ground_m", Fmt(agl),
           "must be >= 0 (0: no limit above the ground)");
  if (agl > 0.0 && !(agl > c.constraints.d)) {
    r.Fail(
        "constraints.z_max_above_ground_m", Fmt(agl),
        "must be above constraints.d_m (" + Fmt(c.constraints.d) + "), or no altitude is allowed");
  }
  if (agl > 0.0) c.constraints.agl_max = agl;
  const double range = r.Number("sensor.range_m", 0.0);
  if (!(range >= 0.0)) r.Fail("sensor.range_m", Fmt(range), "must be >= 0 (0 = unlimited)");
  c.range_m = range == 0.0 ? core::kUnlimitedRange : range;
  const std::string vis = r.String("sensor.visibility", "auto", {"auto", "exact", "sweep"});
  if (vis != "auto")
    c.visibility = vis == "exact" ? core::VisibilityMethod::kExact : core::VisibilityMethod::kSweep;
  c.K = r.Number("cost.K", 0.0);  // 0: derived from the terrain (core::DefaultK)
  if (!(c.K >= 0.0) || !std::isfinite(c.K))
    r.Fail("cost.K", Fmt(c.K), "must be > 0 (or 0: derived from the terrain)");
  c.noise_std = r.Number("cost.noise_std", 0.0);
  if (!(c.noise_std >= 0.0)) r.Fail("cost.noise_std", Fmt(c.noise_std), "must be >= 0");
  core::OptimizerParams& o = c.optimizer;
  const std::string ok = r.String("optimizer.kind", "cao", {"cao", "spsa", "hybrid", "random"});
  o.kind = ok == "spsa"     ? core::OptimizerKind::kSpsa
           : ok == "hybrid" ? core::OptimizerKind::kHybrid
           : ok == "random" ? core::OptimizerKind::kRandom
                            : core::OptimizerKind::kCao;
  o.alpha = r.Number("optimizer.alpha", 0.0);  // 0: derived from the terrain (core::DefaultAlpha)
  if (!(o.alpha >= 0.0) || !std::isfinite(o.alpha)) {
    r.Fail("optimizer.alpha", Fmt(o.alpha), "must be > 0 (or 0: derived from the terrain)");
  }
  o.eta = r.Number("optimizer.eta", 0.25);
  if (!(o.eta > 0.0 && o.eta < 0.5))
    r.Fail("optimizer.eta", Fmt(o.eta), "must be in (0, 0.5) (the paper's (3.12))");
  o.L = r.Int("optimizer.L", 0, 0, 100000, "0 = 6M + 1");
  o.N = r.Int("optimizer.N", 0, 0, 100000, "0 = 6M");
  o.T_h = r.Int("optimizer.T_h", -1, -1, 100000, "-1 = L");
  o.explore = r.Int("optimizer.explore", 0, 0, 100000, "0 = L");
  o.rule = r.String("optimizer.feasibility", "keep_robot", {"keep_robot", "discard_candidate"}) ==
                   "discard_candidate"
               ? core::FeasibilityRule::kDiscardCandidate
               : core::FeasibilityRule::kKeepRobot;
  o.hybrid_spsa_steps = r.Int("optimizer.spsa_steps", 15, 0, 1000000);
  o.seed = static_cast<std::uint64_t>(
      r.Integer("optimizer.seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  c.flight.speed_limit_mps = r.Number("flight.speed_limit_mps", 0.5);
  if (!(c.flight.speed_limit_mps > 0.0))
    r.Fail("flight.speed_limit_mps", Fmt(c.flight.speed_limit_mps), "must be > 0");
  c.flight.dt_s = r.Number("flight.dt_s", 0.1);
  if (!(c.flight.dt_s > 0.0)) r.Fail("flight.dt_s", Fmt(c.flight.dt_s), "must be > 0");
  c.flight.collision_gain = r.Number("flight.collision_gain", 5.0);
  if (!(c.flight.collision_gain > 0.0))
    r.Fail("flight.collision_gain", Fmt(c.flight.collision_gain), "must be > 0");
  if (c.flight.collision_gain * c.flight.dt_s > 0.5) {
    r.Fail("flight.collision_gain", Fmt(c.flight.collision_gain),
           "collision_gain * flight.dt_s must be <= 0.5 so the barrier holds between ticks");
  }
  c.max_ticks_per_iteration = r.Int("flight.max_ticks_per_iteration", 400, 1, 1000000);
  const std::string mode = r.String("time.mode", "lockstep", {"lockstep", "real_time"});
  s.time_mode = mode == "lockstep" ? TimeMode::kLockstep : TimeMode::kRealTime;
  ReadRealTime(r, c.flight.dt_s, "flight.dt_s", false, &s.real_time);
  c.arrive_m = r.Number("flight.arrive_m", c.arrive_m);
  if (!(c.arrive_m > 0.0 && c.arrive_m <= 1.0)) {
    r.Fail("flight.arrive_m", Fmt(c.arrive_m),
           "must be in (0, 1] (m from its waypoint a robot counts as there)");
  }
  if (const YAML::Node m = r.Peek("dynamics.model");
      m.IsDefined() && m.IsScalar() && m.Scalar() != "single_integrator") {
    r.Fail("dynamics.model", m.Scalar(),
           "the cao mission flies the paper's single integrator (single_integrator) only");
  }
  r.String("dynamics.model", "single_integrator", {"single_integrator"});
  // 0: 300 iterations after CAO's exploration (300 + E), so that a larger team, which explores
  // longer, still gets 300 estimated steps; the same budget for every optimizer.kind.
  c.iterations = r.Int("run.iterations", 0, 0, 1000000, "0 = 300 + L");
  if (c.iterations == 0)
    c.iterations = 300 + core::ExplorationIterations(o, static_cast<int>(c.starts.size()));
  c.ceiling_stride = r.Int("run.ceiling_stride", 4, 1, 1000000);
  s.startup_timeout_s = r.Seconds("run.startup_timeout_s", 30.0, 1.0);
  s.boot_wait_s = r.Seconds("run.boot_wait_s", 10.0, 1.0);
  s.cut_timeout_s = r.Seconds("run.cut_timeout_s", 120.0, 1.0);
  s.stall_timeout_s = r.Seconds("run.stall_timeout_s", 60.0, 1.0);
  s.wal_sync = r.String("run.wal_sync", "process", {"process", "power"}) == "power";
  s.network = ReadNetwork(r);
  s.faults = ReadFaults(r, static_cast<int>(c.starts.size()), true);
  r.RejectUnknown();
  for (const core::Vec3& p : c.starts) t.keep_clear.emplace_back(p.x(), p.y());
  o.area_x = t.x;
  o.area_y = t.y;
  o.z_max = c.constraints.z_max;
  c.constraints.x = t.x;
  c.constraints.y = t.y;
  c.flight.d_r = c.constraints.d_r;
  for (std::size_t i = 0; i < c.starts.size(); ++i) {
    const core::Vec3& p = c.starts[i];
    const std::string key = "robots.start[" + std::to_string(i) + "]";
    if (kind != "file" && (!t.x.Contains(p.x()) || !t.y.Contains(p.y())))
      r.Fail(key, Fmt(p.x()) + ", " + Fmt(p.y()), "outside the terrain");
    if (p.z() > c.constraints.z_max) r.Fail(key, Fmt(p.z()), "above constraints.z_max_m");
  }
  return s;
}

// camera.* and scene.*: the drones' cameras and what they photograph (CameraSpec).
// A snapshot or an angle record is taken at the end of a tick, so its time is a whole number of
// ticks (a time past the end is the last tick's: a default list may outrun a short mission).
// 0.013 with ticks of 0.05 s is refused, not moved to 0: the user meant another time.
void RequireTickTimes(Reader& r, const std::string& key, const std::vector<double>& times,
                      double dt_s) {
  for (double ts : times) {
    if (!(ts >= 0.0)) r.Fail(key, Fmt(ts), "times must be >= 0");
    const double k = std::round(ts / dt_s);
    if (std::abs(k * dt_s - ts) > 1e-9 * std::max(ts, dt_s)) {
      r.Fail(key, Fmt(ts),
             "must be a whole number of steps of time.dt_s = " + Fmt(dt_s) + " (the nearest are " +
                 Fmt(std::floor(ts / dt_s) * dt_s) + " and " + Fmt(std::ceil(ts / dt_s) * dt_s) +
                 ")");
    }
  }
}

CameraSpec ReadCamera(Reader& r, double dt_s) {
  CameraSpec c;
  c.enabled = r.Bool("camera.enabled", false);
  c.width_px = r.Int("camera.width_px", 640, 16, 8192);
  c.height_px = r.Int("camera.height_px", 480, 16, 8192);
  const double hfov_deg = r.Number("camera.hfov_deg", 80.0);
  if (!(hfov_deg > 1.0 && hfov_deg < 170.0))
    r.Fail("camera.hfov_deg", Fmt(hfov_deg), "must be in (1, 170)");
  c.hfov_rad = hfov_deg * std::numbers::pi / 180.0;
  const std::string mount = r.String("camera.mount", "nadir", {"nadir", "oblique", "look_at"});
  c.mount = mount == "nadir"
                ? core::CameraMount::kNadir
                : (mount == "oblique" ? core::CameraMount::kOblique : core::CameraMount::kLookAt);
  const double pitch_deg = r.Number("camera.pitch_deg", 90.0);
  if (!(pitch_deg > 0.0 && pitch_deg <= 90.0))
    r.Fail("camera.pitch_deg", Fmt(pitch_deg), "must be in (0, 90]");
  c.pitch_rad = pitch_deg * std::numbers::pi / 180.0;
  c.rate_hz = r.Number("camera.rate_hz", 1.0);
  if (!(c.rate_hz > 0.0 && c.rate_hz <= 1.0 / dt_s)) {
    r.Fail("camera.rate_hz", Fmt(c.rate_hz),
           "must be in (0, 1/time.dt_s] (at most one image per drone per tick)");
  }
  // Images fall on ticks: 1/(rate·dt) must be a whole number of ticks (no silent rounding).
  const double every = 1.0 / (c.rate_hz * dt_s);
  c.every_ticks = std::llround(every);
  if (std::abs(every - static_cast<double>(c.every_ticks)) > 1e-9 * every) {
    r.Fail("camera.rate_hz", Fmt(c.rate_hz),
           "1/(rate_hz * time.dt_s) = " + Fmt(every) + " must be a whole number of ticks");
  }
  c.min_move_m = r.Number("camera.min_move_m", 0.1);
  if (!(c.min_move_m >= 0.0)) r.Fail("camera.min_move_m", Fmt(c.min_move_m), "must be >= 0");
  c.noise_sigma = r.Number("camera.noise_sigma", 0.0);
  if (!(c.noise_sigma >= 0.0 && c.noise_sigma <= 64.0))
    r.Fail("camera.noise_sigma", Fmt(c.noise_sigma), "must be in [0, 64]");
  c.exposure = r.Number("camera.exposure", 1.0);
  if (!(c.exposure > 0.0 && c.exposure <= 4.0))
    r.Fail("camera.exposure", Fmt(c.exposure), "must be in (0, 4]");
  core::SceneSpec& sc = c.scene;
  sc.relief_m = r.Number("scene.relief_m", sc.relief_m);
  if (!(sc.relief_m >= 0.0)) r.Fail("scene.relief_m", Fmt(sc.relief_m), "must be >= 0");
  sc.ground_cells = r.Int("scene.ground_cells", sc.ground_cells, 1, 512);
  sc.blocks = r.Int("scene.blocks", sc.blocks, 0, 64);
  sc.block_size_m = r.Range("scene.block_size_m", sc.block_size_m);
  if (!(sc.block_size_m.lo > 0.0))
    r.Fail("scene.block_size_m", Fmt(sc.block_size_m.lo), "must be > 0");
  sc.block_height_m = r.Range("scene.block_height_m", sc.block_height_m);
  if (!(sc.block_height_m.lo > 0.0))
    r.Fail("scene.block_height_m", Fmt(sc.block_height_m.lo), "must be > 0");
  sc.block_gap_m = r.Number("scene.block_gap_m", sc.block_gap_m);
  if (!(sc.block_gap_m >= 0.0)) r.Fail("scene.block_gap_m", Fmt(sc.block_gap_m), "must be >= 0");
  sc.texel_m = r.Number("scene.texel_m", sc.texel_m);
  if (!(sc.texel_m >= 1e-4 && sc.texel_m <= 0.1))
    r.Fail("scene.texel_m", Fmt(sc.texel_m), "must be in [1e-4, 0.1]");
  c.scene_seed = static_cast<std::uint64_t>(
      r.Integer("scene.seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  return c;
}

Scenario BuildAngleAware(Reader& r, const std::string& source) {
  using std::numbers::pi;
  Scenario s;
  s.source = source;
  s.name = r.String("name", "unnamed");
  // The name becomes a run directory (runs/NAME-TIME): one path component, nothing hidden.
  static const std::regex kName(R"(^[A-Za-z0-9][A-Za-z0-9._-]*$)");
  if (s.name.size() > kMaxNameLength || !std::regex_match(s.name, kName)) {
    r.Fail("name", s.name,
           "must be letters, digits, '.', '_' or '-', starting with a letter or digit, at most " +
               std::to_string(kMaxNameLength) + " characters (it names the run directory)");
  }
  s.mission = r.String("mission", "angle_aware", {"angle_aware", "cao"}) == "cao"
                  ? Mission::kCao
                  : Mission::kAngleAware;
  if (s.mission == Mission::kCao) {
    return BuildCao(r, std::move(s));
  }
  s.angle_aware.exact_field = r.String("field", "compressed", {"compressed", "exact"}) == "exact";
  const std::string controller =
      r.String("controller", "angle_aware", {"angle_aware", "angle_blind", "lawnmower"});
  s.angle_aware.angle_blind = controller == "angle_blind";
  s.angle_aware.survey = controller == "lawnmower";
  s.angle_aware.survey_side_overlap = r.Number("survey.side_overlap", 0.7);
  if (!(s.angle_aware.survey_side_overlap >= 0.0 && s.angle_aware.survey_side_overlap < 1.0)) {
    r.Fail("survey.side_overlap", Fmt(s.angle_aware.survey_side_overlap), "must be in [0, 1)");
  }
  s.domain_id = r.Int("dds.domain", 42, 0, 232);

  const std::string mode = r.String("time.mode", "lockstep", {"lockstep", "real_time"});
  s.time_mode = mode == "lockstep" ? TimeMode::kLockstep : TimeMode::kRealTime;
  core::AngleAwareSetup& a = s.angle_aware;
  a.dt_s = r.Number("time.dt_s", 0.05);
  if (!(a.dt_s > 0.0)) r.Fail("time.dt_s", Fmt(a.dt_s), "must be > 0");
  ReadRealTime(r, a.dt_s, "time.dt_s", true, &s.real_time);
  const double duration = r.Number("time.duration_s", 200.0);
  if (!(duration > 0.0)) r.Fail("time.duration_s", Fmt(duration), "must be > 0");
  const double ticks = std::round(duration / a.dt_s);
  if (std::abs(ticks * a.dt_s - duration) > 1e-9 * duration || ticks < 1 || ticks > 1e9) {
    r.Fail("time.duration_s", Fmt(duration),
           "must be a whole number of steps of time.dt_s = " + Fmt(a.dt_s));
  }
  a.ticks = static_cast<std::int64_t>(ticks);

  core::ControllerParams& c = a.controller;
  c.field_x = r.Range("drone_field.x_m", {-1.5, 1.5});
  c.field_y = r.Range("drone_field.y_m", {-1.5, 1.5});
  a.field_cell_m = r.Number("drone_field.cell_m", 0.03);
  if (!(a.field_cell_m > 0.0)) r.Fail("drone_field.cell_m", Fmt(a.field_cell_m), "must be > 0");
  std::int64_t field_cells = 0;
  try {
    field_cells = static_cast<std::int64_t>(
                      core::WholeCells(c.field_x.length(), a.field_cell_m, "drone_field.x_m")) *
                  core::WholeCells(c.field_y.length(), a.field_cell_m, "drone_field.y_m");
  } catch (const std::invalid_argument& e) {
    r.Fail("drone_field.cell_m", Fmt(a.field_cell_m), e.what());
  }
  if (field_cells > kMaxDroneFieldCells) {
    r.Fail("drone_field.cell_m", Fmt(a.field_cell_m),
           "gives " + std::to_string(field_cells) + " cells; at most " +
               std::to_string(kMaxDroneFieldCells));
  }

  a.altitude_m = r.Number("drones.altitude_m", 1.0);
  c.speed_limit_mps = r.Number("drones.speed_limit_mps", 0.5);
  if (!(c.speed_limit_mps > 0.0))
    r.Fail("drones.speed_limit_mps", Fmt(c.speed_limit_mps), "must be > 0");
  {
    const bool tracker = r.String("dynamics.model", "single_integrator",
                                  {"single_integrator", "velocity_tracker"}) == "velocity_tracker";
    core::VelocityTracker t;
    t.tau_s = r.Number("dynamics.tau_s", t.tau_s);
    if (!(t.tau_s >= 0.0 && t.tau_s <= 10.0))
      r.Fail("dynamics.tau_s", Fmt(t.tau_s), "must be in [0, 10]");
    t.accel_limit_mps2 = r.Number("dynamics.accel_limit_mps2", t.accel_limit_mps2);
    if (!(t.accel_limit_mps2 > 0.0)) {
      r.Fail("dynamics.accel_limit_mps2", Fmt(t.accel_limit_mps2), "must be > 0");
    }
    if (tracker) s.tracker = t;
  }
  a.starts = r.PointList("drones.start", {{1.0, 0.2}, {-1.0, -0.2}, {0.0, 0.5}});
  const std::int64_t count = r.Integer("drones.count", static_cast<std::int64_t>(a.starts.size()),
                                       1, 1000, "need at least one drone, at most 1000");
  if (a.starts.empty()) r.Fail("drones.start", "[]", "need at least one drone");
  if (count != static_cast<std::int64_t>(a.starts.size())) {
    r.Fail("drones.count", std::to_string(count),
           "does not match the " + std::to_string(a.starts.size()) + " positions in drones.start");
  }
  if (a.starts.size() > 1000) r.Fail("drones.count", std::to_string(count), "at most 1000 drones");

  core::VirtualFieldSpec& t = a.target;
  t.x = r.Range("target.x_m", {-1.0, 1.0});
  t.y = r.Range("target.y_m", {-1.0, 1.0});
  t.z = r.Range("target.z_m", {0.0, 0.5});
  t.theta_h = r.Range("target.theta_h_rad", {-pi, pi});
  t.theta_v = r.Range("target.theta_v_rad", {pi / 3.0, pi / 2.0});
  t.cell_x_m = r.Number("target.cell_x_m", 0.02);
  t.cell_y_m = r.Number("target.cell_y_m", 0.02);
  t.cell_z_m = r.Number("target.cell_z_m", 0.1);
  t.cell_theta_h_rad = r.Number("target.cell_theta_h_rad", pi / 30.0);
  t.cell_theta_v_rad = r.Number("target.cell_theta_v_rad", pi / 30.0);

  core::CoverageParams& cov = c.coverage;
  cov.sigma_m = r.Number("coverage.sigma_m", 0.1);
  if (!(cov.sigma_m > 0.0)) r.Fail("coverage.sigma_m", Fmt(cov.sigma_m), "must be > 0");
  c.epsilon = r.Number("coverage.epsilon", 1e-4);
  if (!(c.epsilon > 0.0)) r.Fail("coverage.epsilon", Fmt(c.epsilon), "must be > 0");
  cov.gamma = r.Number("coverage.gamma", 0.1);
  if (!(cov.gamma >= 0.0)) r.Fail("coverage.gamma", Fmt(cov.gamma), "must be >= 0");
  cov.delta = r.Number("coverage.delta", 5.0);
  if (!(cov.delta > 0.0)) r.Fail("coverage.delta", Fmt(cov.delta), "must be > 0");
  cov.a = r.Number("coverage.a", 5.0);
  if (!(cov.a > 0.0)) r.Fail("coverage.a", Fmt(cov.a), "must be > 0");
  const double trunc = r.Number("coverage.truncation_sigmas", 6.0);
  if (!(trunc > 0.0)) r.Fail("coverage.truncation_sigmas", Fmt(trunc), "must be > 0");
  cov.truncation_radius_m = trunc * cov.sigma_m;

  c.d_ca_m = r.Number("safety.d_ca_m", 0.5);
  if (!(c.d_ca_m >= 0.0)) r.Fail("safety.d_ca_m", Fmt(c.d_ca_m), "must be >= 0");
  c.collision_gain = r.Number("safety.collision_gain", 5.0);
  if (!(c.collision_gain > 0.0))
    r.Fail("safety.collision_gain", Fmt(c.collision_gain), "must be > 0");
  const std::string cm =
      r.String("safety.collision_mode", "all_in_range", {"all_in_range", "nearest"});
  c.collision_mode =
      cm == "nearest" ? core::CollisionMode::kNearestOnly : core::CollisionMode::kAllInRange;
  c.collision_range_m = r.Number("safety.collision_range_m", 1.5);
  if (!(c.collision_range_m >= c.d_ca_m)) {
    r.Fail("safety.collision_range_m", Fmt(c.collision_range_m), "must be >= safety.d_ca_m");
  }
  c.boundary = r.Bool("safety.boundary", true);
  c.boundary_gain = r.Number("safety.boundary_gain", 5.0);
  if (!(c.boundary_gain > 0.0)) r.Fail("safety.boundary_gain", Fmt(c.boundary_gain), "must be > 0");
  if (c.boundary && c.boundary_gain * a.dt_s > 1.0) {
    r.Fail("safety.boundary_gain", Fmt(c.boundary_gain),
           "boundary_gain * time.dt_s must be <= 1 so the boundary barrier holds between steps");
  }

  a.safety_filter = r.String("safety.filter", "refuse", {"refuse", "off"}) == "refuse";

  auto& comp = a.completion;
  comp.enabled = r.Bool("completion.enabled", false);
  comp.target_j_ratio = r.Number("completion.target_J_ratio", 1e-6);
  if (!(comp.target_j_ratio > 0.0 && comp.target_j_ratio < 1.0)) {
    r.Fail("completion.target_J_ratio", Fmt(comp.target_j_ratio), "must be in (0, 1)");
  }
  comp.worth_fraction = r.Number("completion.worth_fraction", 0.1);
  if (!(comp.worth_fraction > 0.0))
    r.Fail("completion.worth_fraction", Fmt(comp.worth_fraction), "must be > 0");
  if (comp.enabled && a.exact_field) {
    r.Fail("completion.enabled", "true",
           "completion mode needs field: compressed (it steers on psi)");
  }
  // Real time, so far: the compressed field's patches (exact mode's terms of (5) and completion
  // mode's stop tick are per lockstep tick).
  if (s.time_mode == TimeMode::kRealTime && a.exact_field) {
    r.Fail("time.mode", "real_time",
           "runs with field: compressed only (exact mode's terms are per lockstep tick)");
  }
  if (s.time_mode == TimeMode::kRealTime && comp.enabled) {
    r.Fail("time.mode", "real_time",
           "runs without completion mode so far (its stop tick is a lockstep tick)");
  }

  s.snapshot_times_s =
      r.NumberList("output.snapshot_times_s", {0.0, 10.0, 25.0, 50.0, 100.0, 200.0});
  RequireTickTimes(r, "output.snapshot_times_s", s.snapshot_times_s, a.dt_s);
  for (const core::Vec2& xy :
       r.PointList("output.angle_points_xy", {{-0.5, -0.2}, {0.0, 0.0}, {0.7, 0.7}})) {
    if (!(xy.x() >= t.x.lo && xy.x() <= t.x.hi && xy.y() >= t.y.lo && xy.y() <= t.y.hi)) {
      r.Fail("output.angle_points_xy", "[" + Fmt(xy.x()) + ", " + Fmt(xy.y()) + "]",
             "must lie in the target's x and y (target.x_m [" + Fmt(t.x.lo) + ", " + Fmt(t.x.hi) +
                 "], target.y_m [" + Fmt(t.y.lo) + ", " + Fmt(t.y.hi) + "])");
    }
    s.angle_points.push_back({xy.x(), xy.y(), t.z.lo});
  }
  if (s.angle_points.size() > kMaxAnglePoints) {
    r.Fail("output.angle_points_xy", std::to_string(s.angle_points.size()) + " points",
           "at most " + std::to_string(kMaxAnglePoints));
  }
  const std::vector<double> pz = r.NumberList("output.angle_points_z", {});
  if (!pz.empty() && pz.size() != s.angle_points.size()) {
    r.Fail("output.angle_points_z", std::to_string(pz.size()) + " values",
           "needs one height per point of output.angle_points_xy");
  }
  for (std::size_t i = 0; i < pz.size(); ++i) {
    if (!(pz[i] >= t.z.lo && pz[i] <= t.z.hi)) {
      r.Fail("output.angle_points_z", Fmt(pz[i]),
             "must lie in the target's z (target.z_m [" + Fmt(t.z.lo) + ", " + Fmt(t.z.hi) + "])");
    }
    s.angle_points[i].z() = pz[i];
  }
  s.angle_times_s = r.NumberList("output.angle_times_s", {40.0});
  RequireTickTimes(r, "output.angle_times_s", s.angle_times_s, a.dt_s);
  s.camera = ReadCamera(r, a.dt_s);
  if (s.camera.enabled && s.time_mode == TimeMode::kRealTime) {
    r.Fail("camera.enabled", "true", "runs in lockstep only so far (time.mode: lockstep)");
  }
  s.map_period_s = r.Seconds("output.map_period_s", 1.0);
  s.startup_timeout_s = r.Seconds("run.startup_timeout_s", 30.0, 1.0);
  s.boot_wait_s = r.Seconds("run.boot_wait_s", 10.0, 1.0);
  s.cut_timeout_s = r.Seconds("run.cut_timeout_s", 120.0, 1.0);
  s.stall_timeout_s = r.Seconds("run.stall_timeout_s", 60.0, 1.0);
  s.checkpoint_period_s = r.Seconds("run.checkpoint_period_s", 5.0);
  s.wal_sync = r.String("run.wal_sync", "process", {"process", "power"}) == "power";
  s.network = ReadNetwork(r);
  s.faults = ReadFaults(r, s.drone_count(), false);

  r.RejectUnknown();

  // Cross-field checks, after every key is known to be well-formed.
  try {
    const core::VirtualField field(t, a.altitude_m);
    if (field.size() > kMaxVirtualFieldCells) {
      r.Fail("target", "(cell sizes)",
             "the virtual field has " + std::to_string(field.size()) + " cells; at most " +
                 std::to_string(kMaxVirtualFieldCells));
    }
    // ζ of every layer is the target grid shifted: its extent is the grid's extent minus the
    // layer offset. All of it must lie in the drone field.
    for (int layer = 0; layer < field.layers(); ++layer) {
      const core::Vec2 off = field.LayerOffset(layer);
      const double x0 = field.CentreX(0) - off.x(), x1 = field.CentreX(field.nx() - 1) - off.x();
      const double y0 = field.CentreY(0) - off.y(), y1 = field.CentreY(field.ny() - 1) - off.y();
      if (x0 < c.field_x.lo || x1 > c.field_x.hi || y0 < c.field_y.lo || y1 > c.field_y.hi) {
        int iz, ith, itv;
        field.LayerIndices(layer, &iz, &ith, &itv);
        std::ostringstream os;
        os << "the target seen from z=" << field.CentreZ(iz)
           << " m, theta_h=" << field.CentreThetaH(ith) << ", theta_v=" << field.CentreThetaV(itv)
           << " needs drone positions x in [" << x0 << ", " << x1 << "], y in [" << y0 << ", " << y1
           << "], outside the drone field; enlarge drone_field.x_m/y_m";
        r.Fail("target", "(box and angles)", os.str());
      }
    }
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    r.Fail("target", "(box and angles)", e.what());
  }
  for (std::size_t i = 0; i < a.starts.size(); ++i) {
    const core::Vec2& p = a.starts[i];
    const std::string key = "drones.start[" + std::to_string(i) + "]";
    const std::string val = "[" + Fmt(p.x()) + ", " + Fmt(p.y()) + "]";
    if (!c.field_x.Contains(p.x()) || !c.field_y.Contains(p.y())) {
      r.Fail(key, val,
             "outside the drone field x " + Fmt(c.field_x.lo) + ".." + Fmt(c.field_x.hi) + ", y " +
                 Fmt(c.field_y.lo) + ".." + Fmt(c.field_y.hi));
    }
    for (std::size_t j = 0; j < i; ++j) {
      const double d = (p - a.starts[j]).norm();
      if (d < c.d_ca_m) {
        r.Fail(key, val,
               "only " + Fmt(d) + " m from drone " + std::to_string(j + 1) +
                   ", closer than safety.d_ca_m = " + Fmt(c.d_ca_m));
      }
    }
  }
  cov.cell_volume = t.cell_x_m * t.cell_y_m * t.cell_z_m * t.cell_theta_h_rad * t.cell_theta_v_rad;
  if (s.camera.enabled) {
    // The scene must fit the target box (blocks placed, relief below its top): built once here
    // so that a scene that cannot be made is refused before anything starts.
    if (!(a.altitude_m > t.z.hi)) {
      r.Fail("drones.altitude_m", Fmt(a.altitude_m),
             "the cameras fly above the target box's top (target.z_m)");
    }
    try {
      std::mt19937_64 rng(s.camera.scene_seed);
      const core::Scene scene(core::Box3{t.x, t.y, t.z}, s.camera.scene, rng);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(source + ": " + e.what());
    }
  }
  return s;
}

Scenario Build(YAML::Node root, const std::string& source) {
  Reader r(root, source);
  Scenario s = BuildAngleAware(r, source);
  s.keys = r.Keys();
  for (KeyValue& k : s.keys) {
    if (k.key == "terrain.file" && !s.cao.terrain_file.empty())
      k.value = StrText(s.cao.terrain_file);
  }
  return s;
}

// The keys as a scenario file: top-level keys, then each section's, in schema order; `comment`
// gives each line's trailing comment (empty: none).
std::string KeysAsYaml(const std::vector<KeyValue>& keys,
                       const std::function<std::string(const KeyValue&)>& comment) {
  std::vector<std::string> sections;  // in order of first appearance; "" = top level
  for (const KeyValue& k : keys) {
    const auto dot = k.key.find('.');
    const std::string section = dot == std::string::npos ? "" : k.key.substr(0, dot);
    if (std::find(sections.begin(), sections.end(), section) == sections.end())
      sections.push_back(section);
  }
  // Top-level scalars first, then sections; faults (top level, a list) stays last.
  std::stable_sort(
      sections.begin(), sections.end(),
      [](const std::string& a, const std::string& b) { return a.empty() && !b.empty(); });
  std::string out;
  auto line = [&](const std::string& text, const KeyValue& k) {
    const std::string c = comment(k);
    out += text;
    if (!c.empty()) out += std::string(text.size() < 40 ? 40 - text.size() : 1, ' ') + "# " + c;
    out += "\n";
  };
  const KeyValue* faults = nullptr;
  for (const std::string& section : sections) {
    if (!section.empty()) out += section + ":\n";
    for (const KeyValue& k : keys) {
      const auto dot = k.key.find('.');
      const std::string ks = dot == std::string::npos ? "" : k.key.substr(0, dot);
      if (ks != section) continue;
      if (k.key == "faults") {
        faults = &k;
        continue;
      }
      line(section.empty() ? k.key + ": " + k.value : "  " + k.key.substr(dot + 1) + ": " + k.value,
           k);
    }
  }
  if (faults != nullptr) line("faults: " + faults->value, *faults);
  return out;
}

}  // namespace

std::string DescribeScenario(const Scenario& s, const std::string& heading) {
  std::string out = "# " + heading + "\n";
  out +=
      "# every key the mission reads, with its value; each comment gives the unit, the meaning and "
      "the\n";
  out += "# default (docs/scenarios.md lists them all). This file is itself a scenario.\n";
  out += KeysAsYaml(s.keys, [](const KeyValue& k) {
    const KeyDoc* d = FindKeyDoc(k.key);
    std::string c = d->unit.empty() ? "" : "[" + std::string(d->unit) + "] ";
    c += "default " + k.default_value +
         (d->default_note.empty() ? "" : " (" + std::string(d->default_note) + ")");
    return c + " — " + std::string(d->meaning);
  });
  return out;
}

std::string ScenarioReference() {
  std::string out =
      "# Scenario reference\n\n"
      "Every key a scenario may hold, for each mission: its default, unit and meaning. A scenario "
      "is YAML;\n"
      "every key is optional; numbers may be multiples of pi (`pi/3`, `-2*pi`). An unknown key, a "
      "wrong\n"
      "type or a value out of range is refused before anything starts, naming the file, the key "
      "and the\n"
      "value. `vantage-launch --print-config SCENARIO` prints a scenario with every key filled "
      "in;\n"
      "`vantage-launch --print-config --mission angle_aware|cao` prints the defaults.\n\n"
      "This file is generated from the schema the loader reads (`common/scenario_schema.cpp` and\n"
      "`common/scenario.cpp`) by `build/bin/vantage-launch --scenario-reference > "
      "docs/scenarios.md`;\n"
      "the test `Scenario.ReferenceDocIsTheSchema` fails when they differ.\n";
  for (const std::string mission : {"angle_aware", "cao"}) {
    const Scenario s = LoadScenarioText("mission: " + mission + "\n", "defaults");
    out +=
        "\n## mission: " + mission + "\n\n| key | default | unit | meaning |\n|---|---|---|---|\n";
    for (const KeyValue& k : s.keys) {
      const KeyDoc* d = FindKeyDoc(k.key);
      const std::string def =
          d->default_note.empty() ? "`" + k.default_value + "`" : std::string(d->default_note);
      std::string meaning(d->meaning);
      for (std::size_t i = meaning.find('|'); i != std::string::npos; i = meaning.find('|', i + 2))
        meaning.replace(i, 1, "\\|");
      out += "| `" + k.key + "` | " + def + " | " + std::string(d->unit) + " | " + meaning + " |\n";
    }
  }
  return out;
}

std::string ParseFaultTarget(const std::string& text, int drones, FaultSpec* f) {
  if (text == "coordinator" || text == "simulator") {
    f->process = text;
    f->drone = 0;
    return "";
  }
  static const std::regex kAgent(R"(^agent ([0-9]{1,6})$)");
  std::smatch m;
  if (!std::regex_match(text, m, kAgent)) return "must be 'agent N', 'coordinator' or 'simulator'";
  const int id = std::stoi(m[1].str());
  if (id < 1 || id > drones) return "the mission has drones 1.." + std::to_string(drones);
  f->process = "agent";
  f->drone = id;
  return "";
}

bool ParseNumberOrPi(const std::string& text, double* value) {
  static const std::regex kPi(
      R"(^\s*([+-])?\s*(([0-9]+(\.[0-9]*)?|\.[0-9]+)\s*\*?\s*)?pi\s*(/\s*([0-9]+(\.[0-9]*)?))?\s*$)");
  static const std::regex kNum(R"(^\s*[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?\s*$)");
  std::smatch m;
  // strtod, not stod: "1e400" gives inf (refused as not finite), not an exception.
  if (std::regex_match(text, kNum)) {
    *value = std::strtod(text.c_str(), nullptr);
    return true;
  }
  if (std::regex_match(text, m, kPi)) {
    double v = std::numbers::pi;
    if (m[2].matched) v *= std::strtod(m[3].str().c_str(), nullptr);
    if (m[5].matched) {
      const double d = std::strtod(m[6].str().c_str(), nullptr);
      if (d == 0.0) return false;
      v /= d;
    }
    if (m[1].matched && m[1].str() == "-") v = -v;
    *value = v;
    return true;
  }
  return false;
}

namespace {
// yaml-cpp keeps both entries of a repeated key and finds the first: refuse it instead, at any
// depth (faults are a list of mappings).
void RejectDuplicateKeys(const YAML::Node& node, const std::string& prefix,
                         const std::string& source) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      RejectDuplicateKeys(node[i], prefix + "[" + std::to_string(i) + "]", source);
    }
    return;
  }
  if (!node.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;  // refused later as a non-string key
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    if (!seen.insert(kv.first.Scalar()).second) {
      throw ScenarioError(source + ": line " + std::to_string(kv.first.Mark().line + 1) + ": " +
                          key + ": key given twice (the second would be ignored)");
    }
    RejectDuplicateKeys(kv.second, key, source);
  }
}
}  // namespace

Scenario LoadScenarioText(const std::string& text, const std::string& source,
                          const std::vector<std::string>& overrides) {
  if (text.size() > kMaxScenarioBytes) {
    throw ScenarioError(source + ": " + std::to_string(text.size()) +
                        " bytes: a scenario is at most " + std::to_string(kMaxScenarioBytes) +
                        " bytes (large data such as a terrain goes in its own file)");
  }
  if (ScanYaml(text, source)) {
    throw ScenarioError(source +
                        ": (top level): ~: a scenario must be a mapping of sections, not null");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": line " + std::to_string(e.mark.line + 1) +
                        ": not valid YAML: " + e.msg);
  }
  RejectDuplicateKeys(root, "", source);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw ScenarioError(source + ": (top level): a scenario must be a mapping of sections");
  for (const std::string& o : overrides) ApplyOverride(root, source, o);
  Scenario s = Build(root, source);
  s.yaml = KeysAsYaml(s.keys, [](const KeyValue&) { return std::string(); });
  return s;
}

Scenario LoadScenarioFile(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    io::RequireRegularFile(path, kMaxScenarioBytes, "the scenario file");
  } catch (const std::runtime_error& e) {
    throw ScenarioError(e.what());
  }
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // An empty file is a mistake (a wrong path, a truncated copy), not a request for the defaults.
  bool empty = true;
  {
    std::stringstream ls(text);
    std::string line;
    while (empty && std::getline(ls, line)) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first != std::string::npos && line[first] != '#') empty = false;
    }
  }
  if (empty) {
    throw ScenarioError(
        path +
        ": (top level): (empty): the scenario file is empty; give at least `mission:` "
        "(deploy/scenarios holds examples)");
  }
  Scenario s = LoadScenarioText(text, path, overrides);
  // The terrain file, on the host that launches (a process reading the mission topic on another
  // host may have none): a regular file of bounded size, or the launch is refused now — not
  // once five processes have started (--print-config too).
  if (s.mission == config::Mission::kCao && !s.cao.terrain_file.empty()) {
    try {
      io::RequireRegularFile(s.cao.terrain_file, 1ull << 30, "the terrain file");
    } catch (const std::runtime_error& e) {
      throw ScenarioError(path + ": terrain.file: " + e.what());
    }
  }
  return s;
}

}  // namespace vantage::config

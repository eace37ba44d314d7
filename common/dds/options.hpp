// Command-line options every DDS process shares.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <string>

#include "common/dds/participant.hpp"
#include "common/process.hpp"

namespace vantage::dds {

/// --domain, --dds-interface, --dds-peer. `domain_help` says what the default is.
inline void AddDdsOptions(CLI::App& app, int* domain_id, TransportOptions* transport,
                          const std::string& domain_help = "DDS domain id") {
  auto* domain = app.add_option("--domain", *domain_id, domain_help)->check(CLI::Range(0, 232));
  if (*domain_id < 0) domain->default_str("scenario");  // -1: the scenario's dds.domain
  app.add_option("--dds-interface", transport->interfaces,
                 "UDP interface IP (default: loopback only)");
  app.add_option("--dds-peer", transport->peers, "unicast discovery peer IP (another host)");
  app.add_option(
      "--secure", transport->pki_dir,
      "DDS Security on, with the mission PKI in this directory (deploy/pki/make_pki.sh)");
  app.add_option("--identity", transport->identity,
                 "with --secure: the identity to use from the PKI (default: this process's role)");
  app.add_option("--lease", transport->lease_s,
                 "participant lease in seconds (default 2): a killed process is noticed within "
                 "about this long; "
                 "use the same value for every process of a mission")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            // CLI::Range lets nan through (every comparison with it is false).
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (end == v.c_str() || *end != '\0' || !(x >= 0.2 && x <= 3600.0)) {
              return v + ": must be a number of seconds in [0.2, 3600]";
            }
            return "";
          },
          "SECONDS in [0.2, 3600]"));
  app.add_option_function<std::string>(
         "--results", [](const std::string& path) { process::SetResultsFile(path); },
         "write this process's final counts (and real-time figures) to this JSON file as well "
         "as to its log (vantage-launch passes logs/NAME.results.json and reads it back)")
      ->type_name("FILE");
  if (transport->mission_id.empty()) transport->mission_id = "vantage";
  app.add_option("--mission-id", transport->mission_id,
                 "the mission's id: it prefixes every DDS partition, so two missions on one domain "
                 "never mix "
                 "(vantage-launch draws a new one per run; give every process of a hand-started "
                 "mission the same)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            const std::string why = CheckMissionId(v);
            return why.empty() ? "" : v + ": " + why;
          },
          "ID"));
  app.add_option("--dds-profiles", transport->dds_profiles,
                 "Fast DDS XML profiles: a <data_writer>/<data_reader> profile named after a topic "
                 "(vantage/pose) "
                 "sets its QoS; FASTRTPS_DEFAULT_PROFILES_FILE is read as well")
      // Read at once: a file Fast DDS refuses is a bad command line (exit 2) in every process,
      // also a launcher that runs the mission in one process and would not read it otherwise.
      ->check(CLI::Validator([](std::string& v) { return TryLoadProfiles(v); }, "FILE"));
  app.add_flag(
      "--ros2-names", transport->ros2_names,
      "ROS 2 names: topics rt/vantage/..., types vantage::msg::dds_::Name_, so ROS 2 tools see the "
      "topics (every process of the mission alike; not with --secure)");
  app.add_flag("--dds-shm", transport->shared_memory,
               "add Fast DDS shared memory to UDP (faster on one host; a killed and restarted peer "
               "may not match)");
}

}  // namespace vantage::dds

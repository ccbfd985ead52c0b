// tendril-cli mcap info / recover: look at and repair MCAP recordings
// (no DDS involved).

#include <cstdio>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_info.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/mcap/mcap_recover.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"

namespace tendril::cli {
namespace {

constexpr const char* kMcapUsage = R"(usage:
  tendril-cli mcap info FILE
      topics, types, message counts, duration and rates of a recording;
      validates every CRC on the way
  tendril-cli mcap recover FILE [--out F]
      rebuild a valid file from every complete chunk of a truncated or
      damaged recording (default F: FILE with .recovered.mcap)
)";

int Fail(const std::string& what) {
  services::Log(what);
  return 2;
}

std::string DefaultRecoverPath(const std::string& in) {
  const std::string ext = ".mcap";
  if (in.size() > ext.size() &&
      in.compare(in.size() - ext.size(), ext.size(), ext) == 0) {
    return in.substr(0, in.size() - ext.size()) + ".recovered.mcap";
  }
  return in + ".recovered.mcap";
}

}  // namespace

int McapInfoCommand(int argc, char** argv) {
  std::vector<std::string> positionals;
  services::ArgParser args("tendril-cli mcap info", kMcapUsage);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 3)) return *code;
  if (positionals.size() != 1) return Fail("mcap info needs one FILE");
  try {
    const mcap::McapReader reader = mcap::McapReader::Open(positionals[0]);
    std::fputs(mcap::FormatMcapSummary(mcap::SummarizeMcap(reader)).c_str(),
               stdout);
  } catch (const mcap::McapError& e) {
    return Fail(positionals[0] + ": " + e.what() +
                " (try tendril-cli mcap recover)");
  }
  return 0;
}

int McapRecoverCommand(int argc, char** argv) {
  std::vector<std::string> positionals;
  std::string out;
  services::ArgParser args("tendril-cli mcap recover", kMcapUsage);
  args.Text("--out", &out);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 3)) return *code;
  if (positionals.size() != 1) return Fail("mcap recover needs one FILE");
  mcap::RecoverRequest request;
  request.input = positionals[0];
  request.output = out.empty() ? DefaultRecoverPath(request.input) : out;
  try {
    const mcap::RecoverResult r = mcap::RecoverMcap(request);
    std::printf("recovered %llu messages from %llu chunks into %s\n",
                static_cast<unsigned long long>(r.messages),
                static_cast<unsigned long long>(r.chunks_recovered),
                request.output.c_str());
    if (r.chunks_dropped > 0) {
      std::printf("dropped %llu damaged chunks\n",
                  static_cast<unsigned long long>(r.chunks_dropped));
    }
    std::printf("input %s; read %llu bytes%s%s\n",
                r.input_was_complete ? "was complete" : "was cut short",
                static_cast<unsigned long long>(r.valid_bytes),
                r.stop_reason.empty() ? "" : "; stopped at ",
                r.stop_reason.c_str());
  } catch (const mcap::McapError& e) {
    return Fail(request.input + ": " + e.what());
  }
  return 0;
}

}  // namespace tendril::cli

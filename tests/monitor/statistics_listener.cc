// statistics_listener: a headless stand-in for Fast DDS Monitor that
// subscribes to the Fast DDS statistics topics and prints every sample.
//
// It exits 0 once every --expect-process has shown up in a PhysicalData
// sample, one of them has reported publication throughput and, with two or
// more, a history-to-history latency has come for data sent from one to
// another; 1 on timeout; 2 on bad usage.

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/statistics/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/statistics/topic_names.hpp>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "observer_participant.h"
#include "typesPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace stats = eprosima::fastdds::statistics;
using eprosima::fastrtps::types::ReturnCode_t;

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

const char kUsage[] =
    "usage: statistics_listener [--domain N] [--profile NAME]\n"
    "                           [--expect-process P]... [--timeout S]\n"
    "Subscribes, as Fast DDS Monitor does, to the Fast DDS statistics\n"
    "topics and prints one line a sample.\n"
    "  --domain N           domain id (default: TENDRIL_DOMAIN_ID, else the\n"
    "                       profile's)\n"
    "  --profile NAME       participant profile for the transports (default\n"
    "                       tendril_participant_local; builtin: Fast DDS's\n"
    "                       default transports, as Fast DDS Monitor uses,\n"
    "                       multicast discovery on every interface)\n"
    "  --expect-process P   wait for a PhysicalData sample of process P: a\n"
    "                       pid (Fast DDS 2.9 sends the pid as the process),\n"
    "                       or a program name, matched against the pid's\n"
    "                       command line when the host is this one\n"
    "                       (repeatable; all must show up)\n"
    "  --timeout S          give up after S seconds (default 20)\n"
    "Exit 0 once every expected process has PhysicalData, one of them\n"
    "publication throughput and (with two or more) a history-to-history\n"
    "latency from one to another; 1 on timeout; 2 on bad usage.\n";

struct Options {
  int domain = -1;
  std::string profile = "tendril_participant_local";
  std::vector<std::string> expect;
  double timeout_s = 20.0;
};

// Returns 0 to go on, else the exit code (help: 0 after printing, so -1).
int ParseArgs(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return -1;
    }
    const bool has_value = i + 1 < argc;
    if (a == "--domain" && has_value) {
      o->domain = tendril::monitor::ParseDomain(argv[++i]);
      if (o->domain < 0) {
        std::fprintf(stderr, "--domain needs a domain id from 0 to 232\n");
        return 2;
      }
    } else if (a == "--profile" && has_value) {
      o->profile = argv[++i];
    } else if (a == "--expect-process" && has_value) {
      o->expect.push_back(argv[++i]);
      if (o->expect.back().empty()) {
        std::fprintf(stderr, "--expect-process needs a non-empty text\n");
        return 2;
      }
    } else if (a == "--timeout" && has_value) {
      char* end = nullptr;
      errno = 0;
      o->timeout_s = std::strtod(argv[++i], &end);
      // Finite and bounded, so the deadline arithmetic cannot overflow.
      if (errno != 0 || *end != '\0' || !std::isfinite(o->timeout_s) ||
          o->timeout_s <= 0 || o->timeout_s > 86400) {
        std::fprintf(stderr, "--timeout needs seconds in (0, 86400]\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "unknown or incomplete option '%s'\n%s", a.c_str(),
                   kUsage);
      return 2;
    }
  }
  if (o->expect.empty()) {
    std::fprintf(stderr, "give at least one --expect-process\n%s", kUsage);
    return 2;
  }
  return 0;
}

// Strings come from other processes: print them printable and bounded.
std::string Clean(const std::string& s) {
  constexpr size_t kMax = 200;
  std::string out;
  for (size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (s.size() > kMax) out += "...";
  return out;
}

std::string Hex(const uint8_t* bytes, size_t n) {
  std::string out;
  char buf[4];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, i == 0 ? "%02x" : ".%02x", bytes[i]);
    out += buf;
  }
  return out;
}

// Fast DDS's own notation: prefix|entity id.
std::string GuidText(const stats::detail::GUID_s& g) {
  return Hex(g.guidPrefix().value().data(), 12) + "|" +
         Hex(g.entityId().value().data(), 4);
}

std::string Prefix(const stats::detail::GUID_s& g) {
  return Hex(g.guidPrefix().value().data(), 12);
}

bool AllDigits(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// The program name of a process that a PhysicalData sample names: Fast DDS
// 2.9 sends host "<hostname>:<id>" and process "<pid>", so a name can only
// be had here, from /proc, when the host is this machine. Empty otherwise.
std::string LocalProgramName(const std::string& host,
                             const std::string& process) {
  char name[256] = {};
  if (!AllDigits(process) || process.size() > 9 ||
      gethostname(name, sizeof name - 1) != 0 ||
      host.substr(0, host.find(':')) != name) {
    return "";
  }
  std::ifstream cmdline("/proc/" + process + "/cmdline");
  std::string argv0;
  std::getline(cmdline, argv0, '\0');
  return argv0.substr(argv0.rfind('/') + 1);
}

// A pid must equal the process field; a name is a substring of it or of the
// local program name.
bool Matches(const std::string& want, const std::string& process,
             const std::string& program) {
  if (AllDigits(want)) return process == want;
  return process.find(want) != std::string::npos ||
         (!program.empty() && program.find(want) != std::string::npos);
}

// fastddsgen 2.3's deserialize() catches only NotEnoughMemoryException, and
// Fast DDS calls it on its receive thread to compute keys: a bad
// encapsulation (BadParamException) would end the process there. Any
// exception is a sample that does not deserialize.
template <class Generated>
class SafeType : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload,
                   void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

// What has been seen so far, and whether it is enough.
struct Progress {
  std::vector<std::string> expect;
  // By participant prefix: the process field and its local program name.
  std::map<std::string, std::pair<std::string, std::string>> process_of;
  std::set<std::string> throughput;  // prefixes with throughput samples
  std::set<std::pair<std::string, std::string>> latency;  // writer, reader
  std::map<std::string, int> samples;                     // per topic
  std::map<std::string, double> first_s;  // per topic, since the start
  std::chrono::steady_clock::time_point start =
      std::chrono::steady_clock::now();
  int dropped = 0;

  std::vector<std::string> MissingProcesses() const {
    std::vector<std::string> missing;
    for (const std::string& want : expect) {
      bool found = false;
      for (const auto& [prefix, process] : process_of) {
        found = found || Matches(want, process.first, process.second);
      }
      if (!found) missing.push_back(want);
    }
    return missing;
  }
  // Whether a participant is one of an expected process.
  bool Expected(const std::string& prefix) const {
    auto it = process_of.find(prefix);
    if (it == process_of.end()) return false;
    for (const std::string& want : expect) {
      if (Matches(want, it->second.first, it->second.second)) return true;
    }
    return false;
  }
  bool ThroughputSeen() const {
    for (const std::string& prefix : throughput) {
      if (Expected(prefix)) return true;
    }
    return false;
  }
  // Data went from one expected process to another (moot with one).
  bool LatencySeen() const {
    if (expect.size() < 2) return true;
    for (const auto& [writer, reader] : latency) {
      if (writer != reader && Expected(writer) && Expected(reader)) {
        return true;
      }
    }
    return false;
  }
  bool Done() const {
    return MissingProcesses().empty() && ThroughputSeen() && LatencySeen();
  }
};

// One statistics topic: its reader and how to print and record a sample.
struct Stream {
  std::string name;  // short name, printed first on each line
  dds::DataReader* reader = nullptr;
  std::shared_ptr<void> sample;
  void (*handle)(const std::string&, void*, Progress*) = nullptr;
};

void OnPhysical(const std::string& name, void* p, Progress* progress) {
  auto* s = static_cast<stats::PhysicalData*>(p);
  const std::string program = LocalProgramName(s->host(), s->process());
  std::printf("%s participant=%s host=%s user=%s process=%s program=%s\n",
              name.c_str(), GuidText(s->participant_guid()).c_str(),
              Clean(s->host()).c_str(), Clean(s->user()).c_str(),
              Clean(s->process()).c_str(), Clean(program).c_str());
  progress->process_of[Prefix(s->participant_guid())] = {s->process(), program};
}

void OnDiscovery(const std::string& name, void* p, Progress*) {
  auto* s = static_cast<stats::DiscoveryTime*>(p);
  std::printf("%s local=%s remote=%s time=%llu host=%s user=%s process=%s\n",
              name.c_str(), GuidText(s->local_participant_guid()).c_str(),
              GuidText(s->remote_entity_guid()).c_str(),
              static_cast<unsigned long long>(s->time()),
              Clean(s->host()).c_str(), Clean(s->user()).c_str(),
              Clean(s->process()).c_str());
}

void OnEntityData(const std::string& name, void* p, Progress* progress) {
  auto* s = static_cast<stats::EntityData*>(p);
  std::printf("%s entity=%s data=%g\n", name.c_str(),
              GuidText(s->guid()).c_str(), static_cast<double>(s->data()));
  if (name == "publication_throughput") {
    progress->throughput.insert(Prefix(s->guid()));
  }
}

void OnWriterReader(const std::string& name, void* p, Progress* progress) {
  auto* s = static_cast<stats::WriterReaderData*>(p);
  std::printf("%s writer=%s reader=%s data=%g\n", name.c_str(),
              GuidText(s->writer_guid()).c_str(),
              GuidText(s->reader_guid()).c_str(),
              static_cast<double>(s->data()));
  progress->latency.insert(
      {Prefix(s->writer_guid()), Prefix(s->reader_guid())});
}

// Takes every waiting sample of one stream. A sample that does not
// deserialize is counted and skipped, never fatal.
void Drain(Stream* st, Progress* progress) {
  for (int n = 0; n < 1000; ++n) {  // Bounded: the others get their turn.
    dds::SampleInfo info;
    ReturnCode_t rc;
    try {
      rc = st->reader->take_next_sample(st->sample.get(), &info);
    } catch (const std::exception& e) {
      ++progress->dropped;
      std::fprintf(stderr, "%s: dropped a sample (%s)\n", st->name.c_str(),
                   e.what());
      continue;
    } catch (...) {
      ++progress->dropped;
      std::fprintf(stderr, "%s: dropped a sample\n", st->name.c_str());
      continue;
    }
    if (rc == ReturnCode_t::RETCODE_NO_DATA) return;
    if (rc != ReturnCode_t::RETCODE_OK) {
      ++progress->dropped;
      std::fprintf(stderr, "%s: take failed (%d), sample dropped\n",
                   st->name.c_str(), static_cast<int>(rc()));
      return;
    }
    if (!info.valid_data) continue;  // A disposal: nothing to print.
    if (progress->samples[st->name]++ == 0) {
      progress->first_s[st->name] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                        progress->start)
              .count();
    }
    st->handle(st->name, st->sample.get(), progress);
  }
}

// Fast DDS declares a global ::dds (Topic.hpp), so the code that says
// dds:: lives in here, not in main.
int Run(int argc, char** argv) {
  Options opt;
  if (int rc = ParseArgs(argc, argv, &opt); rc != 0) return rc < 0 ? 0 : rc;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // One line a sample, at once.

  std::string error;
  dds::DomainParticipant* participant =
      tendril::monitor::CreateObserverParticipant(
          opt.profile, opt.domain, "tendril_statistics_listener", &error);
  if (participant == nullptr) {
    std::fprintf(stderr, "statistics_listener: %s\n", error.c_str());
    return 2;
  }
  dds::Subscriber* subscriber =
      participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);

  // The types, under the exact names the statistics writers register.
  dds::TypeSupport physical(new SafeType<stats::PhysicalDataPubSubType>());
  dds::TypeSupport discovery(new SafeType<stats::DiscoveryTimePubSubType>());
  dds::TypeSupport entity(new SafeType<stats::EntityDataPubSubType>());
  dds::TypeSupport writer_reader(
      new SafeType<stats::WriterReaderDataPubSubType>());
  for (dds::TypeSupport* t : {&physical, &discovery, &entity, &writer_reader}) {
    t->register_type(participant);
  }
  struct Want {
    const char* short_name;
    const char* topic;
    dds::TypeSupport* type;
    void (*handle)(const std::string&, void*, Progress*);
  };
  const Want wants[] = {
      {"physical_data", stats::PHYSICAL_DATA_TOPIC, &physical, OnPhysical},
      {"discovered_entity", stats::DISCOVERY_TOPIC, &discovery, OnDiscovery},
      {"publication_throughput", stats::PUBLICATION_THROUGHPUT_TOPIC, &entity,
       OnEntityData},
      {"history2history_latency", stats::HISTORY_LATENCY_TOPIC, &writer_reader,
       OnWriterReader},
  };

  // The recommended statistics reader QoS (reliable, transient local, keep
  // last 100): it matches the writers' reliable, transient-local, pull-mode
  // QoS, and transient local brings the PhysicalData written before we came.
  std::vector<Stream> streams;
  dds::WaitSet waitset;
  int status = 0;
  for (const Want& w : wants) {
    dds::Topic* topic = participant->create_topic(
        w.topic, w.type->get_type_name(), dds::TOPIC_QOS_DEFAULT);
    dds::DataReader* reader =
        topic == nullptr ? nullptr
                         : subscriber->create_datareader(
                               topic, stats::dds::STATISTICS_DATAREADER_QOS);
    if (reader == nullptr) {
      std::fprintf(stderr, "statistics_listener: cannot subscribe to %s\n",
                   w.topic);
      status = 2;
      break;
    }
    reader->get_statuscondition().set_enabled_statuses(
        dds::StatusMask::data_available());
    waitset.attach_condition(reader->get_statuscondition());
    Stream st;
    st.name = w.short_name;
    st.reader = reader;
    st.sample.reset(w.type->create_data(),
                    [type = *w.type](void* d) mutable { type.delete_data(d); });
    st.handle = w.handle;
    streams.push_back(st);
  }

  Progress progress;
  progress.expect = opt.expect;
  const auto deadline =
      progress.start +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(opt.timeout_s));
  while (status == 0 && !progress.Done()) {
    if (g_stop || std::chrono::steady_clock::now() >= deadline) {
      status = 1;
      break;
    }
    dds::ConditionSeq active;
    waitset.wait(active, eprosima::fastrtps::Duration_t(0, 100000000));
    for (Stream& st : streams) Drain(&st, &progress);
  }

  if (status == 0) {
    std::printf("statistics_listener: attached: saw PhysicalData of");
    for (const std::string& e : opt.expect) std::printf(" '%s'", e.c_str());
    std::printf(", their publication throughput and latency between them\n");
    std::printf("statistics_listener: first sample after");
    for (const auto& [name, t] : progress.first_s) {
      std::printf(" %s %.2f s;", name.c_str(), t);
    }
    std::printf(" done after %.2f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                              progress.start)
                    .count());
  } else if (!streams.empty() && streams.size() == std::size(wants)) {
    // Say what was missing and why it may be: no match, or a QoS mismatch.
    if (g_stop) {
      std::fprintf(stderr, "statistics_listener: stopped early:");
    } else {
      std::fprintf(stderr,
                   "statistics_listener: timed out after %g s:", opt.timeout_s);
    }
    for (const std::string& m : progress.MissingProcesses()) {
      std::fprintf(stderr, " no PhysicalData of '%s';", m.c_str());
    }
    if (!progress.ThroughputSeen()) {
      std::fprintf(stderr, " no publication throughput from them;");
    }
    if (!progress.LatencySeen()) {
      std::fprintf(stderr, " no history-to-history latency between them;");
    }
    std::fprintf(stderr, "\n");
    for (Stream& st : streams) {
      dds::SubscriptionMatchedStatus matched;
      dds::RequestedIncompatibleQosStatus incompatible;
      st.reader->get_subscription_matched_status(matched);
      st.reader->get_requested_incompatible_qos_status(incompatible);
      std::fprintf(stderr,
                   "  %s: %d writers matched, %d incompatible QoS, %d "
                   "samples\n",
                   st.name.c_str(), matched.current_count,
                   incompatible.total_count, progress.samples[st.name]);
    }
  }
  if (progress.dropped > 0) {
    std::fprintf(stderr, "statistics_listener: dropped %d bad samples\n",
                 progress.dropped);
  }

  for (Stream& st : streams) {
    waitset.detach_condition(st.reader->get_statuscondition());
  }
  streams.clear();  // Frees the samples while the types are registered.
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(
      participant);
  return status;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }

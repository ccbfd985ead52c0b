// cyclone_listener: a Cyclone DDS subscriber of tendril-planner's knots and
// planner status, proving that a non-Fast-DDS participant can read them.
//
// usage: cyclone_listener [--domain N] [--min-knots N] [--plan-id N]
//                         [--timeout S]
//
// Prints one line per valid sample ("knot ..." or "status ...") and, at the
// end, one "result ..." line. Exits 0 once it has a final planner status
// (force_closure or no_force_closure) of the plan and at least --min-knots
// knots of that same plan; 1 on timeout, 2 on bad arguments or a DDS setup
// error, 3 when the planner reports that the plan failed.
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "tendril/msg/Plan.h"

// fastddsgen -typeros2 registers the ROS 2 type names, not the IDL's scoped
// names that idlc puts in the descriptors; DDS matches on type name.
static const char* const kKnotTypeName =
    "tendril::msg::dds_::KnotConfiguration_";
static const char* const kStatusTypeName = "tendril::msg::dds_::PlannerStatus_";
// services/common/include/tendril/services/topics.h.
static const char* const kKnotTopic = "rt/tendril/planner/knots";
static const char* const kStatusTopic = "rt/tendril/planner/status";

enum { kExitOk = 0, kExitTimeout = 1, kExitUsage = 2, kExitPlanFailed = 3 };
enum { kMaxPlans = 16, kBatch = 32 };

static volatile sig_atomic_t g_stop = 0;
static void OnSignal(int sig) {
  (void)sig;
  g_stop = 1;
}

// Knots seen of one plan id; indices should arrive as 0, 1, 2, ... from the
// single reliable writer, so anything else is counted as out of order.
typedef struct {
  uint64_t plan_id;
  uint32_t knots;
  uint32_t out_of_order;
  int64_t last_index;
} PlanKnots;

typedef struct {
  PlanKnots plans[kMaxPlans];
  int nplans;
  int have_final;
  uint64_t final_plan;
  tendril_msg_PlannerState final_state;
  uint32_t final_metric_knots;
} Tally;

static const char* StateName(int32_t s) {
  // Names as tendril-cli prints them; an out-of-range value must not index
  // past the table.
  static const char* const names[] = {
      "idle",          "probing",          "paused",
      "force_closure", "no_force_closure", "failed"};
  if (s < 0 || s >= (int32_t)(sizeof names / sizeof names[0])) {
    return "unknown";
  }
  return names[s];
}

static PlanKnots* FindPlan(Tally* t, uint64_t plan_id, int create) {
  for (int i = 0; i < t->nplans; ++i) {
    if (t->plans[i].plan_id == plan_id) return &t->plans[i];
  }
  if (!create || t->nplans == kMaxPlans) return NULL;
  PlanKnots* p = &t->plans[t->nplans++];
  memset(p, 0, sizeof *p);
  p->plan_id = plan_id;
  p->last_index = -1;
  return p;
}

static int ParseU64(const char* s, uint64_t max, uint64_t* out) {
  if (s == NULL || *s == '\0' || *s == '-') return 0;
  char* end = NULL;
  errno = 0;
  const unsigned long long v = strtoull(s, &end, 10);
  if (errno != 0 || *end != '\0' || v > max) return 0;
  *out = (uint64_t)v;
  return 1;
}

static int ParseSeconds(const char* s, double* out) {
  if (s == NULL || *s == '\0') return 0;
  char* end = NULL;
  errno = 0;
  const double v = strtod(s, &end);
  if (errno != 0 || *end != '\0' || !(v > 0.0) || v > 86400.0) return 0;
  *out = v;
  return 1;
}

static void Usage(FILE* f) {
  fprintf(f,
          "usage: cyclone_listener [--domain N] [--min-knots N] [--plan-id N] "
          "[--timeout S]\n"
          "  --domain N     DDS domain (default: $TENDRIL_DOMAIN_ID, else 0)\n"
          "  --min-knots N  knots of the plan needed before exiting 0 (1)\n"
          "  --plan-id N    only this plan counts (default: the plan of the\n"
          "                 first final status)\n"
          "  --timeout S    give up after S seconds, exit 1 (60)\n");
}

static void OnKnot(Tally* t, const tendril_msg_KnotConfiguration* k) {
  // Cyclone has already validated the CDR stream (lengths, enum ranges);
  // still, never trust a buffer pointer with a non-zero length blindly.
  const uint32_t sections = k->configuration.sections._buffer != NULL
                                ? k->configuration.sections._length
                                : 0;
  const uint32_t contacts =
      k->contacts._buffer != NULL ? k->contacts._length : 0;
  // path_length_m sits after two sequences: a wrong alignment or length
  // anywhere before it would show here.
  printf("knot plan_id=%" PRIu64 " index=%" PRIu32 " moved_section=%" PRIu32
         " sections=%" PRIu32 " contacts=%" PRIu32 " path_length_m=%.9g\n",
         k->plan_id, k->index, k->moved_section, sections, contacts,
         k->metrics.path_length_m);
  PlanKnots* p = FindPlan(t, k->plan_id, 1);
  if (p == NULL) return;  // More plans than this test ever runs: ignore.
  if ((int64_t)k->index != p->last_index + 1) ++p->out_of_order;
  p->last_index = k->index;
  ++p->knots;
}

static void OnStatus(Tally* t, const tendril_msg_PlannerStatus* s,
                     int has_plan_filter, uint64_t plan_filter) {
  const int32_t state = (int32_t)s->state;
  printf("status plan_id=%" PRIu64 " state=%s knots=%" PRIu32
         " message=\"%s\"\n",
         s->plan_id, StateName(state), s->metrics.knots,
         s->message != NULL ? s->message : "");
  if (has_plan_filter && s->plan_id != plan_filter) return;
  if (t->have_final) return;  // The first final status decides the plan.
  if (state == tendril_msg_PLANNER_FORCE_CLOSURE ||
      state == tendril_msg_PLANNER_NO_FORCE_CLOSURE ||
      state == tendril_msg_PLANNER_FAILED) {
    t->have_final = 1;
    t->final_plan = s->plan_id;
    t->final_state = s->state;
    t->final_metric_knots = s->metrics.knots;
  }
}

// Takes everything waiting on `reader` (loaned samples, returned at once).
static void Drain(dds_entity_t reader, int is_knots, Tally* t,
                  int has_plan_filter, uint64_t plan_filter) {
  for (;;) {
    void* samples[kBatch] = {NULL};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) {
      if (n < 0) {
        fprintf(stderr, "cyclone_listener: dds_take: %s\n", dds_strretcode(n));
      }
      return;
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data || samples[i] == NULL) continue;
      if (is_knots) {
        OnKnot(t, samples[i]);
      } else {
        OnStatus(t, samples[i], has_plan_filter, plan_filter);
      }
    }
    dds_return_loan(reader, samples, n);
    if (n < kBatch) return;
  }
}

// idlc's descriptor under another type name. Its members are const, so it
// is copied by initialisation, member by member (Cyclone 0.10's layout).
static dds_topic_descriptor_t WithTypeName(const dds_topic_descriptor_t* d,
                                           const char* type_name) {
  const dds_topic_descriptor_t out = {
      .m_size = d->m_size,
      .m_align = d->m_align,
      .m_flagset = d->m_flagset,
      .m_nkeys = d->m_nkeys,
      .m_typename = type_name,
      .m_keys = d->m_keys,
      .m_nops = d->m_nops,
      .m_ops = d->m_ops,
      .m_meta = d->m_meta,
      .type_information = d->type_information,
      .type_mapping = d->type_mapping,
      .restrict_data_representation = d->restrict_data_representation};
  return out;
}

static uint32_t MatchedWriters(dds_entity_t reader) {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader, &st) != DDS_RETCODE_OK) {
    return 0;
  }
  return st.current_count;
}

int main(int argc, char** argv) {
  uint64_t domain = 0;
  const char* env_domain = getenv("TENDRIL_DOMAIN_ID");
  if (env_domain != NULL && *env_domain != '\0' &&
      !ParseU64(env_domain, 232, &domain)) {
    fprintf(stderr, "cyclone_listener: bad TENDRIL_DOMAIN_ID '%s'\n",
            env_domain);
    return kExitUsage;
  }
  uint64_t min_knots = 1;
  uint64_t plan_filter = 0;
  int has_plan_filter = 0;
  double timeout_s = 60.0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    int ok = 0;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      Usage(stdout);
      return kExitOk;
    } else if (strcmp(a, "--domain") == 0) {
      ok = ParseU64(v, 232, &domain);
    } else if (strcmp(a, "--min-knots") == 0) {
      ok = ParseU64(v, UINT32_MAX, &min_knots);
    } else if (strcmp(a, "--plan-id") == 0) {
      ok = has_plan_filter = ParseU64(v, UINT64_MAX, &plan_filter);
    } else if (strcmp(a, "--timeout") == 0) {
      ok = ParseSeconds(v, &timeout_s);
    }
    if (!ok) {
      fprintf(stderr, "cyclone_listener: bad argument '%s%s%s'\n", a,
              v != NULL ? " " : "", v != NULL ? v : "");
      Usage(stderr);
      return kExitUsage;
    }
    ++i;
  }
  // One line per sample even when stdout is a file the test script greps.
  setvbuf(stdout, NULL, _IOLBF, 0);
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);

  // Locals of main: they outlive the topics made from them.
  const dds_topic_descriptor_t knot_desc =
      WithTypeName(&tendril_msg_KnotConfiguration_desc, kKnotTypeName);
  const dds_topic_descriptor_t status_desc =
      WithTypeName(&tendril_msg_PlannerStatus_desc, kStatusTypeName);

  const dds_entity_t participant =
      dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr,
            "cyclone_listener: dds_create_participant(%" PRIu64
            "): %s (check CYCLONEDDS_URI)\n",
            domain, dds_strretcode(participant));
    return kExitUsage;
  }
  int code = kExitUsage;
  const dds_entity_t knot_topic =
      dds_create_topic(participant, &knot_desc, kKnotTopic, NULL, NULL);
  const dds_entity_t status_topic =
      dds_create_topic(participant, &status_desc, kStatusTopic, NULL, NULL);
  if (knot_topic < 0 || status_topic < 0) {
    fprintf(stderr, "cyclone_listener: dds_create_topic: %s\n",
            dds_strretcode(knot_topic < 0 ? knot_topic : status_topic));
    goto done;
  }

  // QoS as knot_reader and latched_reader in
  // deploy/profiles/tendril_profiles.xml; plain CDR (XCDR1) as Fast DDS 2.9
  // writes it.
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qos_t* knot_qos = dds_create_qos();
  dds_qset_reliability(knot_qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(knot_qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(knot_qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_data_representation(knot_qos, 1, xcdr1);
  dds_qos_t* status_qos = dds_create_qos();
  dds_qset_reliability(status_qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(status_qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(status_qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_data_representation(status_qos, 1, xcdr1);
  const dds_entity_t knot_reader =
      dds_create_reader(participant, knot_topic, knot_qos, NULL);
  const dds_entity_t status_reader =
      dds_create_reader(participant, status_topic, status_qos, NULL);
  dds_delete_qos(knot_qos);
  dds_delete_qos(status_qos);
  if (knot_reader < 0 || status_reader < 0) {
    fprintf(stderr, "cyclone_listener: dds_create_reader: %s\n",
            dds_strretcode(knot_reader < 0 ? knot_reader : status_reader));
    goto done;
  }

  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t knot_cond =
      dds_create_readcondition(knot_reader, DDS_ANY_STATE);
  const dds_entity_t status_cond =
      dds_create_readcondition(status_reader, DDS_ANY_STATE);
  if (waitset < 0 || knot_cond < 0 || status_cond < 0 ||
      dds_waitset_attach(waitset, knot_cond, knot_reader) < 0 ||
      dds_waitset_attach(waitset, status_cond, status_reader) < 0) {
    fprintf(stderr, "cyclone_listener: cannot set up the waitset\n");
    goto done;
  }
  fprintf(stderr, "cyclone_listener: domain %" PRIu64 ", %s (%s), %s (%s)\n",
          domain, kKnotTopic, kKnotTypeName, kStatusTopic, kStatusTypeName);

  Tally tally;
  memset(&tally, 0, sizeof tally);
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  code = kExitTimeout;
  while (!g_stop) {
    // Short slices so that SIGINT/SIGTERM and the deadline are noticed.
    dds_attach_t triggered[2];
    const dds_return_t nt =
        dds_waitset_wait(waitset, triggered, 2, DDS_MSECS(100));
    if (nt < 0) {
      fprintf(stderr, "cyclone_listener: dds_waitset_wait: %s\n",
              dds_strretcode(nt));
      code = kExitUsage;
      break;
    }
    Drain(knot_reader, 1, &tally, has_plan_filter, plan_filter);
    Drain(status_reader, 0, &tally, has_plan_filter, plan_filter);
    if (tally.have_final) {
      const PlanKnots* p = FindPlan(&tally, tally.final_plan, 0);
      const uint32_t got = p != NULL ? p->knots : 0;
      if (tally.final_state == tendril_msg_PLANNER_FAILED) {
        fprintf(stderr, "cyclone_listener: plan %" PRIu64 " failed\n",
                tally.final_plan);
        code = kExitPlanFailed;
      } else if (got >= min_knots) {
        code = kExitOk;
      }
      if (code != kExitTimeout) {
        printf("result plan_id=%" PRIu64 " state=%s knots=%" PRIu32
               " last_index=%" PRId64 " out_of_order=%" PRIu32
               " status_knots=%" PRIu32 "\n",
               tally.final_plan, StateName((int32_t)tally.final_state), got,
               p != NULL ? p->last_index : -1, p != NULL ? p->out_of_order : 0,
               tally.final_metric_knots);
        break;
      }
    }
    if (dds_time() >= deadline) {
      // The plan that counts: the final status's, else the one asked for.
      const PlanKnots* p = NULL;
      if (tally.have_final) {
        p = FindPlan(&tally, tally.final_plan, 0);
      } else if (has_plan_filter) {
        p = FindPlan(&tally, plan_filter, 0);
      }
      fprintf(stderr,
              "cyclone_listener: timeout after %.1f s: %s, %" PRIu32
              " knots of that plan (need %" PRIu64
              "); matched writers: knots %" PRIu32 ", status %" PRIu32 "\n",
              timeout_s,
              tally.have_final ? "final status received"
                               : "no final planner status",
              p != NULL ? p->knots : 0, min_knots, MatchedWriters(knot_reader),
              MatchedWriters(status_reader));
      break;
    }
  }
  if (g_stop && code == kExitTimeout) {
    fprintf(stderr, "cyclone_listener: interrupted before the plan ended\n");
  }

done:
  // Deleting the participant deletes every entity made under it.
  dds_delete(participant);
  return code;
}

// cyclone_garbage_writer: publishes malformed knots and planner statuses
// (malformed.idl under the real type names) so that the interop test can
// check that cyclone_listener drops them and does not crash.
//
// usage: cyclone_garbage_writer [--domain N] [--seconds S]
//
// Writes each kind of bad sample a few times (reliable, transient local, so
// a reader that joins later still gets them), then stays S seconds (5) for
// readers to match and fetch them. Exits 0, or 2 on a DDS error.
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "malformed.h"

static const char* const kKnotTypeName =
    "tendril::msg::dds_::KnotConfiguration_";
static const char* const kStatusTypeName = "tendril::msg::dds_::PlannerStatus_";
static const char* const kKnotTopic = "rt/tendril/planner/knots";
static const char* const kStatusTopic = "rt/tendril/planner/status";

// The stand-in's descriptor under the real type name and without XTypes
// type information: Cyclone then matches the topic on the type name alone,
// as it would with a peer that sends no type information.
static dds_topic_descriptor_t Disguised(const dds_topic_descriptor_t* d,
                                        const char* type_name) {
  const dds_topic_descriptor_t out = {
      .m_size = d->m_size,
      .m_align = d->m_align,
      .m_flagset = d->m_flagset & ~(uint32_t)DDS_TOPIC_XTYPES_METADATA,
      .m_nkeys = d->m_nkeys,
      .m_typename = type_name,
      .m_keys = d->m_keys,
      .m_nops = d->m_nops,
      .m_ops = d->m_ops,
      .m_meta = d->m_meta,
      .type_information = {NULL, 0},
      .type_mapping = {NULL, 0},
      .restrict_data_representation = d->restrict_data_representation};
  return out;
}

static dds_entity_t Writer(dds_entity_t participant,
                           const dds_topic_descriptor_t* desc,
                           const char* topic_name, const dds_qos_t* qos) {
  const dds_entity_t topic =
      dds_create_topic(participant, desc, topic_name, NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone_garbage_writer: topic %s: %s\n", topic_name,
            dds_strretcode(topic));
    return topic;
  }
  const dds_entity_t w = dds_create_writer(participant, topic, qos, NULL);
  if (w < 0) {
    fprintf(stderr, "cyclone_garbage_writer: writer %s: %s\n", topic_name,
            dds_strretcode(w));
  }
  return w;
}

static const char kUsage[] =
    "usage: cyclone_garbage_writer [--domain N] [--seconds S]\n";

int main(int argc, char** argv) {
  unsigned long domain = 0;
  double seconds = 5.0;
  const char* env_domain = getenv("TENDRIL_DOMAIN_ID");
  if (env_domain != NULL) domain = strtoul(env_domain, NULL, 10);
  // Options come in pairs; anything else is a usage error.
  if (argc % 2 == 0) {
    fputs(kUsage, stderr);
    return 2;
  }
  for (int i = 1; i < argc; i += 2) {
    char* end = NULL;
    errno = 0;
    if (strcmp(argv[i], "--domain") == 0) {
      domain = strtoul(argv[i + 1], &end, 10);
    } else if (strcmp(argv[i], "--seconds") == 0) {
      seconds = strtod(argv[i + 1], &end);
    }
    if (end == NULL || *end != '\0' || errno != 0) {
      fputs(kUsage, stderr);
      return 2;
    }
  }
  if (domain > 232 || !(seconds > 0.0 && seconds < 3600.0)) {
    fputs(kUsage, stderr);
    return 2;
  }

  const dds_topic_descriptor_t truncated_knot =
      Disguised(&tendril_interop_test_TruncatedKnot_desc, kKnotTypeName);
  const dds_topic_descriptor_t huge_knot =
      Disguised(&tendril_interop_test_HugeSequenceKnot_desc, kKnotTypeName);
  const dds_topic_descriptor_t bad_enum_status =
      Disguised(&tendril_interop_test_BadEnumStatus_desc, kStatusTypeName);
  const dds_topic_descriptor_t truncated_status =
      Disguised(&tendril_interop_test_TruncatedStatus_desc, kStatusTypeName);

  const dds_entity_t participant =
      dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone_garbage_writer: participant: %s\n",
            dds_strretcode(participant));
    return 2;
  }
  // Each stand-in in a participant of its own: one participant holds one
  // type per topic name.
  const dds_entity_t participants[4] = {
      participant, dds_create_participant((dds_domainid_t)domain, NULL, NULL),
      dds_create_participant((dds_domainid_t)domain, NULL, NULL),
      dds_create_participant((dds_domainid_t)domain, NULL, NULL)};
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t w_truncated_knot =
      Writer(participants[0], &truncated_knot, kKnotTopic, qos);
  const dds_entity_t w_huge_knot =
      Writer(participants[1], &huge_knot, kKnotTopic, qos);
  const dds_entity_t w_bad_enum =
      Writer(participants[2], &bad_enum_status, kStatusTopic, qos);
  const dds_entity_t w_truncated_status =
      Writer(participants[3], &truncated_status, kStatusTopic, qos);
  dds_delete_qos(qos);
  int code = 0;
  if (w_truncated_knot < 0 || w_huge_knot < 0 || w_bad_enum < 0 ||
      w_truncated_status < 0) {
    code = 2;
    goto done;
  }

  for (uint32_t k = 0; k < 3; ++k) {
    tendril_interop_test_TruncatedKnot a = {.sec = 1};
    tendril_interop_test_HugeSequenceKnot b = {.frame_id = "world",
                                               .plan_id = 7,
                                               .index = k,
                                               .sections_length = UINT32_MAX};
    tendril_interop_test_BadEnumStatus c = {.frame_id = "world",
                                            .plan_id = 7,
                                            .state = 99 + k,
                                            .message = "bad enum"};
    // 3 is PLANNER_FORCE_CLOSURE: a listener fooled by this would stop.
    tendril_interop_test_TruncatedStatus d = {.frame_id = "world",
                                              .plan_id = 7,
                                              .state = 3,
                                              .message_length_half = 0xffff};
    if (dds_write(w_truncated_knot, &a) < 0 || dds_write(w_huge_knot, &b) < 0 ||
        dds_write(w_bad_enum, &c) < 0 ||
        dds_write(w_truncated_status, &d) < 0) {
      fprintf(stderr, "cyclone_garbage_writer: dds_write failed\n");
      code = 2;
      goto done;
    }
  }
  fprintf(stderr,
          "cyclone_garbage_writer: domain %lu: 12 bad samples written\n",
          domain);
  dds_sleepfor((dds_duration_t)(seconds * 1e9));

done:
  for (int i = 0; i < 4; ++i) {
    if (participants[i] > 0) dds_delete(participants[i]);
  }
  return code;
}

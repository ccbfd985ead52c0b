#pragma once

#include <cstdint>
#include <string>

#include "tendril/mcap/mcap_writer.h"

namespace tendril::mcap {

/// What to recover and where to write it.
struct RecoverRequest {
  std::string input;   ///< A possibly truncated or damaged MCAP file.
  std::string output;  ///< The rebuilt file (must differ from input).
  /// Options of the rebuilt file; profile and library come from the
  /// input's Header unless set here.
  McapWriterOptions writer;
  bool keep_input_profile = true;
};

/// What RecoverMcap found and wrote.
struct RecoverResult {
  std::uint64_t messages = 0;          ///< Messages written to the output.
  std::uint64_t chunks_recovered = 0;  ///< Complete chunks with valid CRC.
  std::uint64_t chunks_dropped = 0;    ///< Chunks with bad CRC or data.
  std::uint64_t metadata = 0;          ///< Metadata records kept.
  std::uint64_t valid_bytes = 0;    ///< Offset where reading the input stopped.
  bool input_was_complete = false;  ///< Input reached its Data End/Footer.
  std::string stop_reason;  ///< Why reading stopped early (empty if not).
};

/// Rebuilds a valid, fully indexed MCAP file from every complete record of
/// `request.input`: each chunk whose framing is intact and whose
/// decompressed records match their CRC, every data-section Schema,
/// Channel, Message and Metadata record, up to the first truncated record
/// or the Data End. Damaged chunks are skipped; channels whose schema is
/// lost are dropped with their messages. Throws McapError if the input has
/// no MCAP magic and Header, or the output cannot be written.
RecoverResult RecoverMcap(const RecoverRequest& request);

}  // namespace tendril::mcap

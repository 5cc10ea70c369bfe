// Recovery of an MCAP file whose writer did not finish (killed, crashed, disk pulled): the data
// section is read linearly and every complete, CRC-valid chunk (and every complete attachment and
// metadata record before the first damage) is rewritten into a new, valid, indexed file.
#pragma once

#include <cstdint>
#include <string>

#include "affordflow/mcap/format.h"
#include "affordflow/mcap/writer.h"

namespace affordflow::mcap {

struct RecoverReport {
  uint64_t input_size = 0;
  uint64_t good_offset = 0;  ///< input bytes up to the end of the last complete record
  uint64_t chunks = 0;       ///< complete chunks recovered
  uint64_t messages = 0;
  uint64_t attachments = 0;
  uint64_t metadata = 0;
  bool clean = false;   ///< the input had a complete data section (Data End reached)
  std::string stopped;  ///< why reading stopped early ("" when clean)
};

/// Reads `input`, writes `output` (profile and library taken from the input's header; the
/// compression from `options`). An error only when nothing could be read or `output` cannot be
/// written; damage in the input is described in `report->stopped`.
Result recover(const std::string& input, const std::string& output, WriterOptions options,
               RecoverReport* report);

}  // namespace affordflow::mcap

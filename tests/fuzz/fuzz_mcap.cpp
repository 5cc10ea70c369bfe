// libFuzzer target of the MCAP reader (affordflow's files and foreign ones): open, every record
// through the cursor, every attachment and metadata record of the summary, and a full verify.
// Errors, warnings or a clean read; never a crash, a hang, a leak or an allocation the file
// cannot justify.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "affordflow/mcap/reader.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace affordflow::mcap;
  const std::string path = affordflow::fuzz::write_input("input.mcap", data, size);
  Reader reader;
  Result r = reader.open(path);
  if (!r.ok()) {
    affordflow::fuzz::check_names(r.message(), path);
    return 0;
  }
  {
    RecordCursor cursor(reader);
    ScanEvent event;
    uint64_t records = 0;
    while (cursor.next(&event)) ++records;
    if (!cursor.error().ok()) affordflow::fuzz::check_names(cursor.error().message(), path);
  }
  for (const auto& index : reader.summary().attachments) {
    Attachment a;
    (void)reader.read_attachment(index, &a);
  }
  for (const auto& index : reader.summary().metadata) {
    Metadata m;
    (void)reader.read_metadata(index, &m);
  }
  (void)reader.verify();
  return 0;
}

// `affordflow bag info FILE [--json]`, `bag verify FILE`, `bag recover IN OUT`: MCAP files.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/recover.h"
#include "cli/commands.h"

namespace affordflow::cli {

namespace {

std::string time_text(uint64_t ns) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%llu.%09llu s", static_cast<unsigned long long>(ns / 1000000000),
                static_cast<unsigned long long>(ns % 1000000000));
  return buf;
}

nlohmann::json info_json(const mcap::Reader& r) {
  const mcap::Summary& s = r.summary();
  nlohmann::json j;
  j["file"] = r.path();
  j["size_bytes"] = r.size();
  j["profile"] = s.profile;
  j["library"] = s.library;
  j["summary"] = !r.summary_from_scan() ? "indexed"
                 : r.warnings().empty() ? "scanned (the summary section is absent or incomplete)"
                                        : "scanned (no usable summary section)";
  j["warnings"] = r.warnings();
  j["notes"] = r.notes();
  const mcap::Statistics& st = s.statistics;
  j["messages"] = st.message_count;
  j["chunks"] = s.chunks.empty() ? uint64_t{st.chunk_count} : uint64_t{s.chunks.size()};
  j["start_time_ns"] = st.message_start_time;
  j["end_time_ns"] = st.message_end_time;
  j["duration_s"] = static_cast<double>(st.message_end_time - st.message_start_time) * 1e-9;
  nlohmann::json compression = nlohmann::json::object();
  uint64_t compressed = 0, uncompressed = 0;
  for (const auto& c : s.chunks) {
    compression[c.compression.empty() ? "none" : c.compression] =
        compression.value(c.compression.empty() ? "none" : c.compression, 0) + 1;
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
  }
  j["chunk_compression"] = compression;
  j["chunk_bytes"] = {{"compressed", compressed}, {"uncompressed", uncompressed}};
  nlohmann::json schemas = nlohmann::json::array();
  for (const auto& [id, sc] : s.schemas)
    schemas.push_back(
        {{"id", id}, {"name", sc.name}, {"encoding", sc.encoding}, {"bytes", sc.data.size()}});
  j["schemas"] = schemas;
  nlohmann::json channels = nlohmann::json::array();
  for (const auto& [id, c] : s.channels) {
    const auto sc = s.schemas.find(c.schema_id);
    const auto n = st.channel_message_counts.find(id);
    channels.push_back({{"id", id},
                        {"topic", c.topic},
                        {"schema", sc == s.schemas.end() ? "" : sc->second.name},
                        {"message_encoding", c.message_encoding},
                        {"messages", n == st.channel_message_counts.end() ? 0 : n->second},
                        {"metadata", c.metadata}});
  }
  j["channels"] = channels;
  nlohmann::json attachments = nlohmann::json::array();
  for (const auto& a : s.attachments)
    attachments.push_back({{"name", a.name},
                           {"media_type", a.media_type},
                           {"bytes", a.data_size},
                           {"log_time_ns", a.log_time},
                           {"offset", a.offset}});
  j["attachments"] = attachments;
  nlohmann::json metadata = nlohmann::json::array();
  for (const auto& mi : s.metadata) {
    mcap::Metadata md;
    mcap::Result res = r.read_metadata(mi, &md);
    if (res.ok())
      metadata.push_back({{"name", md.name}, {"values", md.values}});
    else
      metadata.push_back({{"name", mi.name}, {"error", res.message()}});
  }
  j["metadata"] = metadata;
  return j;
}

void print_info(const nlohmann::json& j) {
  std::cout << "file:        " << j["file"].get<std::string>() << " ("
            << j["size_bytes"].get<uint64_t>() << " bytes, " << j["summary"].get<std::string>()
            << ")\n";
  std::cout << "profile:     " << j["profile"].get<std::string>()
            << "   library: " << j["library"].get<std::string>() << "\n";
  std::cout << "messages:    " << j["messages"].get<uint64_t>() << " in "
            << j["chunks"].get<uint64_t>() << " chunk(s) " << j["chunk_compression"].dump() << "\n";
  std::cout << "time range:  " << time_text(j["start_time_ns"].get<uint64_t>()) << " .. "
            << time_text(j["end_time_ns"].get<uint64_t>()) << " (" << j["duration_s"].get<double>()
            << " s)\n";
  std::cout << "channels:\n";
  for (const auto& c : j["channels"])
    std::cout << "  " << c["id"].get<int>() << "  " << c["topic"].get<std::string>() << "  "
              << c["schema"].get<std::string>() << " [" << c["message_encoding"].get<std::string>()
              << "]  " << c["messages"].get<uint64_t>() << " msgs\n";
  std::cout << "schemas:\n";
  for (const auto& s : j["schemas"])
    std::cout << "  " << s["id"].get<int>() << "  " << s["name"].get<std::string>() << " ["
              << s["encoding"].get<std::string>() << "]\n";
  std::cout << "attachments:\n";
  for (const auto& a : j["attachments"])
    std::cout << "  " << a["name"].get<std::string>() << "  " << a["media_type"].get<std::string>()
              << "  " << a["bytes"].get<uint64_t>() << " bytes\n";
  std::cout << "metadata:\n";
  for (const auto& m : j["metadata"]) {
    std::cout << "  " << m["name"].get<std::string>() << ":\n";
    if (m.contains("error")) std::cout << "    error: " << m["error"].get<std::string>() << "\n";
    if (m.contains("values"))
      for (auto it = m["values"].begin(); it != m["values"].end(); ++it)
        std::cout << "    " << it.key() << ": " << it->get<std::string>() << "\n";
  }
  for (const auto& w : j["warnings"]) std::cout << "warning: " << w.get<std::string>() << "\n";
  for (const auto& n : j["notes"]) std::cout << "note: " << n.get<std::string>() << "\n";
}

}  // namespace

void add_bag_command(CLI::App& app, int* exit_code) {
  auto* bag = app.add_subcommand("bag", "MCAP recordings: info, verify, recover");
  bag->require_subcommand(1);

  auto* info = bag->add_subcommand("info",
                                   "channels, schemas, counts, time range, attachments, "
                                   "metadata of an MCAP file");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  info->add_option("file", *file, "MCAP file")->required();
  info->add_flag("--json", *json, "JSON output");
  info->callback([=]() {
    mcap::Reader r;
    mcap::Result res = r.open(*file);
    if (!res.ok()) {
      std::cerr << "error: " << res.message() << "\n";
      *exit_code = 1;
      return;
    }
    const nlohmann::json j = info_json(r);
    if (*json)
      std::cout << j.dump(2) << "\n";
    else
      print_info(j);
    *exit_code = 0;
  });

  auto* verify = bag->add_subcommand("verify", "read every record and check every CRC");
  auto vfile = std::make_shared<std::string>();
  verify->add_option("file", *vfile, "MCAP file")->required();
  verify->callback([=]() {
    mcap::Reader r;
    mcap::Result res = r.open(*vfile);
    if (res.ok()) res = r.verify();
    if (res.ok() && !r.warnings().empty()) res = mcap::Result::Error(r.warnings().front());
    if (!res.ok()) {
      std::cerr << "error: " << res.message() << "\n";
      *exit_code = 1;
      return;
    }
    std::cout << *vfile << ": ok (" << r.summary().statistics.message_count << " messages, "
              << (r.summary().chunks.empty() ? uint64_t{r.summary().statistics.chunk_count}
                                             : uint64_t{r.summary().chunks.size()})
              << " chunks, every CRC checked)\n";
    *exit_code = 0;
  });

  auto* recover = bag->add_subcommand(
      "recover", "rewrite every complete chunk of a damaged or unfinished file into a valid one");
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto compression = std::make_shared<std::string>("zstd");
  recover->add_option("input", *in, "damaged MCAP file")->required();
  recover->add_option("output", *out, "new MCAP file")->required();
  recover->add_option("--compression", *compression, "zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  recover->callback([=]() {
    if (*in == *out) {
      std::cerr << "error: input and output are the same file\n";
      *exit_code = 2;
      return;
    }
    mcap::WriterOptions o;
    o.compression = *compression == "none" ? "" : *compression;
    mcap::RecoverReport rep;
    mcap::Result res = mcap::recover(*in, *out, o, &rep);
    if (!res.ok()) {
      std::cerr << "error: " << res.message() << "\n";
      *exit_code = 1;
      return;
    }
    std::cout << *out << ": " << rep.messages << " messages from " << rep.chunks
              << " complete chunk(s), " << rep.attachments << " attachment(s), " << rep.metadata
              << " metadata record(s); read " << rep.good_offset << " of " << rep.input_size
              << " bytes\n";
    if (!rep.stopped.empty()) std::cout << "stopped at: " << rep.stopped << "\n";
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli

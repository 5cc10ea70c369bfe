#include "affordflow/engine/testing.h"

#include <stdexcept>

namespace affordflow {

class NodeHarness::Context final : public ProcessContext {
 public:
  explicit Context(NodeHarness& h) : h_(h) {}
  const Packet& input(int index) const override {
    static const Packet empty;
    if (index < 0) throw std::runtime_error("unknown input port");
    return index < static_cast<int>(h_.current_.size()) ? h_.current_[index] : empty;
  }
  const std::vector<Packet>& collected(int index) const override {
    if (index < 0 || index >= static_cast<int>(h_.collected_.size()))
      throw std::runtime_error("unknown input port");
    return h_.collected_[index];
  }
  int64_t timestamp() const override { return h_.ts_; }
  void emit(int output, Packet packet) override {
    if (std::string e = emit_problem(h_.decl_, h_.output_types_, output, packet); !e.empty())
      throw std::runtime_error(e);
    packet.sequence = h_.outputs_[output].size();
    h_.outputs_[output].push_back(std::move(packet));
  }
  void end_of_stream() override { h_.ended_ = true; }
  bool stop_requested() const override { return false; }
  void report_progress(const std::string& stage, double fraction) override {
    std::lock_guard lock(h_.progress_mu_);
    h_.progress_.emplace_back(stage, fraction);
  }
  const NodeEnvironment& env() const override { return h_.env_; }

 private:
  NodeHarness& h_;
};

NodeHarness::NodeHarness(const std::string& type, ParamValues params, NodeEnvironment env)
    : info_(NodeRegistry::instance().find(type)), env_(std::move(env)) {
  if (!info_) throw std::invalid_argument("unknown node type '" + type + "'");
  if (env_.name.empty()) env_.name = type;
  std::string problems;
  for (const ParamProblem& p : resolve_params(*info_, env_.name, params))
    problems += (problems.empty() ? "" : "\n") + p.message;
  if (!problems.empty()) throw std::invalid_argument(problems);
  if (env_.type.empty()) env_.type = type;
  if (env_.name.empty()) env_.name = type;
  decl_ = info_->declare(params);
  for (const std::string& problem : check_decl(*info_, decl_))
    problems += (problems.empty() ? "" : "\n") + problem;
  if (!problems.empty()) throw std::invalid_argument(problems);
  output_types_ = output_types(decl_);
  node_ = info_->create(params);
  current_.resize(decl_.inputs().size());
  collected_.resize(decl_.inputs().size());
  outputs_.resize(decl_.outputs().size());
}

NodeHarness::~NodeHarness() = default;

Status NodeHarness::open() {
  return node_->open(env_);
}

Status NodeHarness::fire(const std::map<std::string, Packet>& inputs, int64_t ts) {
  for (auto& p : current_) p = Packet{};
  for (const auto& [port, packet] : inputs) {
    int i = decl_.input_index(port);
    if (i < 0) return Status::Error("no input '" + port + "'");
    current_[i] = packet;
  }
  ts_ = ts;
  Context ctx(*this);
  try {
    return node_->process(ctx);
  } catch (const std::exception& e) {
    return Status::Error(std::string("exception: ") + e.what());
  }
}

Status NodeHarness::run_source(size_t max_firings) {
  for (size_t i = 0; i < max_firings && !ended_; ++i) {
    Status s = fire({}, 0);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Status NodeHarness::fire_collected(const std::map<std::string, std::vector<Packet>>& streams) {
  for (const auto& [port, packets] : streams) {
    int i = decl_.input_index(port);
    if (i < 0) return Status::Error("no input '" + port + "'");
    collected_[i] = packets;
  }
  return fire({}, 0);
}

Status NodeHarness::finish() {
  Context ctx(*this);
  try {
    return node_->finish(ctx);
  } catch (const std::exception& e) {
    return Status::Error(std::string("exception: ") + e.what());
  }
}

const std::vector<Packet>& NodeHarness::outputs(const std::string& port) const {
  int i = decl_.output_index(port);
  if (i < 0) throw std::invalid_argument("no output '" + port + "'");
  return outputs_[i];
}

std::vector<std::pair<std::string, double>> NodeHarness::progress() const {
  std::lock_guard lock(progress_mu_);
  return progress_;
}

}  // namespace affordflow

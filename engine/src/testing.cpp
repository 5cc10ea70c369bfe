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
    if (output < 0 || output >= static_cast<int>(h_.outputs_.size()))
      throw std::runtime_error("emit on an unknown output port");
    packet.sequence = h_.outputs_[output].size();
    h_.outputs_[output].push_back(std::move(packet));
  }
  void end_of_stream() override { h_.ended_ = true; }
  bool stop_requested() const override { return false; }
  const NodeEnvironment& env() const override { return h_.env_; }
  int input_index(std::string_view port) const override { return h_.info_->decl.input_index(port); }
  int output_index(std::string_view port) const override {
    return h_.info_->decl.output_index(port);
  }

 private:
  NodeHarness& h_;
};

NodeHarness::NodeHarness(const std::string& type, ParamValues params, NodeEnvironment env)
    : info_(NodeRegistry::instance().find(type)), env_(std::move(env)) {
  if (!info_) throw std::invalid_argument("unknown node type '" + type + "'");
  for (const auto& [name, value] : params) {
    const ParamInfo* p = info_->find_param(name);
    if (!p) throw std::invalid_argument(type + " has no parameter '" + name + "'");
    if (value.index() != ParamValue(p->default_value).index())
      throw std::invalid_argument(type + "." + name + ": wrong kind of value");
    if (auto e = check_param_value(*p, value); !e.empty())
      throw std::invalid_argument(type + "." + name + " " + e);
  }
  params = with_defaults(*info_, std::move(params));
  if (info_->validate)
    if (auto e = info_->validate(params); !e.empty()) throw std::invalid_argument(type + ": " + e);
  if (env_.type.empty()) env_.type = type;
  if (env_.name.empty()) env_.name = type;
  node_ = info_->create(params);
  current_.resize(info_->decl.inputs().size());
  collected_.resize(info_->decl.inputs().size());
  outputs_.resize(info_->decl.outputs().size());
}

NodeHarness::~NodeHarness() = default;

Status NodeHarness::open() {
  return node_->open(env_);
}

Status NodeHarness::fire(const std::map<std::string, Packet>& inputs, int64_t ts) {
  for (auto& p : current_) p = Packet{};
  for (const auto& [port, packet] : inputs) {
    int i = info_->decl.input_index(port);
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
    int i = info_->decl.input_index(port);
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
  int i = info_->decl.output_index(port);
  if (i < 0) throw std::invalid_argument("no output '" + port + "'");
  return outputs_[i];
}

}  // namespace affordflow

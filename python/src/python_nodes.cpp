// Node types written in Python. A class (python/affordflow/__init__.py: affordflow.Node) declares
// its ports and parameters as class attributes and implements process(ctx); register_node()
// makes it a node type under its own name, with its parameters checked by the loader like any
// node's, and the type `python` takes any such class by module and class name from a graph file.
//
// A Python node runs on the scheduler's worker threads like every node: it takes the GIL for
// each call (open, process, finish), so Python nodes run one at a time while C++ nodes go on in
// parallel. An exception inside Python fails the call with the Python traceback; the scheduler
// adds the node's name, type and the packet's timestamp, as for every node error.
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "affordflow/engine/diagnostics.h"
#include "affordflow/engine/registry.h"
#include "convert.h"
#include "module.h"

namespace affordflow::python {

namespace {

/// The classes registered from Python by type name. Never freed: the node registry outlives the
/// interpreter, and what it holds must not be released after the interpreter is gone.
std::mutex g_classes_mu;
std::map<std::string, PyObject*>* g_classes = new std::map<std::string, PyObject*>();

py::object class_of(const std::string& type) {
  std::lock_guard lock(g_classes_mu);
  auto it = g_classes->find(type);
  if (it == g_classes->end()) return py::none();
  return py::reinterpret_borrow<py::object>(it->second);
}

std::string describe_exception(py::error_already_set& e) {
  try {
    py::object tb = py::module_::import("traceback");
    py::list lines = tb.attr("format_exception")(e.type(), e.value(), e.trace());
    std::string s;
    for (auto l : lines) s += l.cast<std::string>();
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  } catch (...) {
    return e.what();
  }
}

std::string class_label(py::handle cls) {
  try {
    return py::str(cls.attr("__module__")).cast<std::string>() + "." +
           py::str(cls.attr("__qualname__")).cast<std::string>();
  } catch (...) {
    return "?";
  }
}

// ---- parameters --------------------------------------------------------------------------

ParamValue param_from_python(py::handle v, ParamKind kind, const std::string& what) {
  switch (kind) {
    case ParamKind::kBool:
      if (!py::isinstance<py::bool_>(v)) throw py::type_error(what + " is a bool");
      return v.cast<bool>();
    case ParamKind::kInt:
      if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
        throw py::type_error(what + " is an int");
      return v.cast<int64_t>();
    case ParamKind::kDouble:
      if (py::isinstance<py::bool_>(v) ||
          !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw py::type_error(what + " is a float");
      return v.cast<double>();
    case ParamKind::kString:
      if (!py::isinstance<py::str>(v)) throw py::type_error(what + " is a str");
      return v.cast<std::string>();
    case ParamKind::kDoubleList:
      return v.cast<std::vector<double>>();
    case ParamKind::kStringList:
      return v.cast<std::vector<std::string>>();
  }
  return std::string();
}

py::object param_to_python(const ParamValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

ParamKind kind_of_default(py::handle v, const std::string& what) {
  if (py::isinstance<py::bool_>(v)) return ParamKind::kBool;
  if (py::isinstance<py::int_>(v)) return ParamKind::kInt;
  if (py::isinstance<py::float_>(v)) return ParamKind::kDouble;
  if (py::isinstance<py::str>(v)) return ParamKind::kString;
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    bool all_str = py::len(v) > 0;
    for (auto item : v) all_str = all_str && py::isinstance<py::str>(item);
    return all_str ? ParamKind::kStringList : ParamKind::kDoubleList;
  }
  throw py::type_error(what +
                       ": a parameter's default is a bool, int, float, str or a list of "
                       "floats or of strs, not " +
                       py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>());
}

/// The class's `params`: {name: default} or {name: affordflow.Param(default, doc, min, max,
/// choices)}.
std::vector<ParamInfo> params_of(py::handle cls, const std::string& label) {
  std::vector<ParamInfo> out;
  if (!py::hasattr(cls, "params")) return out;
  py::object spec = cls.attr("params");
  if (spec.is_none()) return out;
  if (!py::isinstance<py::dict>(spec))
    throw py::type_error(label + ".params must be a dict of name: default (or affordflow.Param)");
  for (auto [k, v] : py::reinterpret_borrow<py::dict>(spec)) {
    ParamInfo p;
    p.name = py::str(k).cast<std::string>();
    py::object def = py::reinterpret_borrow<py::object>(v);    // owned: a property's value lives on
    if (py::hasattr(v, "default") && py::hasattr(v, "doc")) {  // affordflow.Param
      def = v.attr("default");
      p.doc = py::str(v.attr("doc")).cast<std::string>();
      if (!v.attr("min").is_none()) p.constraint.min = v.attr("min").cast<double>();
      if (!v.attr("max").is_none()) p.constraint.max = v.attr("max").cast<double>();
      if (!v.attr("choices").is_none())
        p.constraint.one_of = v.attr("choices").cast<std::vector<std::string>>();
    }
    const std::string what = label + ".params['" + p.name + "']";
    p.kind = kind_of_default(def, what);
    p.default_value = param_from_python(def, p.kind, what);
    const std::string problem = check_param_value(p, p.default_value);
    if (!problem.empty()) throw py::value_error(what + ": the default: " + problem);
    out.push_back(std::move(p));
  }
  return out;
}

// ---- ports -------------------------------------------------------------------------------

std::string port_types_text() {
  return "PointCloud, Image, FeatureVector, Record, CameraView, CameraInfo, Dataset, MarkerArray, "
         "any";
}

template <class T>
std::string attr_or(py::handle spec, const char* name, T fallback) {
  if (py::isinstance<py::str>(spec) || !py::hasattr(spec, name)) return fallback;
  py::object v = spec.attr(name);
  if (v.is_none()) return fallback;
  return py::str(v).cast<std::string>();
}

bool flag_of(py::handle spec, const char* name) {
  if (py::isinstance<py::str>(spec) || !py::hasattr(spec, name)) return false;
  return py::bool_(spec.attr(name)).cast<bool>();
}

std::vector<std::string> fields_of(py::handle spec) {
  if (py::isinstance<py::str>(spec) || !py::hasattr(spec, "fields")) return {};
  py::object v = spec.attr("fields");
  if (v.is_none()) return {};
  return v.cast<std::vector<std::string>>();
}

/// The ports a class declares, for parameter values `values`: its `inputs` and `outputs` dicts
/// (name: type name, or affordflow.Port), or what its classmethod ports(params) returns.
void declare_ports(py::handle cls, const ParamValues& values, const std::string& label,
                   NodeDecl& d) {
  if (py::hasattr(cls, "doc")) d.doc(py::str(cls.attr("doc")).cast<std::string>());
  d.category(py::hasattr(cls, "category") ? py::str(cls.attr("category")).cast<std::string>()
                                          : std::string("python"));
  const std::string sync =
      py::hasattr(cls, "sync") ? py::str(cls.attr("sync")).cast<std::string>() : "same_timestamp";
  if (sync == "same_timestamp") {
    d.sync(SyncPolicy::kSameTimestamp);
  } else if (sync == "latest") {
    d.sync(SyncPolicy::kLatest);
  } else if (sync == "merge") {
    d.sync(SyncPolicy::kMerge);
  } else {
    throw py::value_error(label + ".sync: '" + sync + "' (same_timestamp, latest, merge)");
  }
  py::object inputs = py::hasattr(cls, "inputs") ? cls.attr("inputs") : py::dict();
  py::object outputs = py::hasattr(cls, "outputs") ? cls.attr("outputs") : py::dict();
  if (py::hasattr(cls, "ports")) {
    py::dict params;
    for (const auto& [k, v] : values) params[py::str(k)] = param_to_python(v);
    py::object both = cls.attr("ports")(params);
    if (!py::isinstance<py::tuple>(both) || py::len(both) != 2)
      throw py::type_error(label + ".ports(params) returns (inputs, outputs)");
    inputs = both[py::int_(0)];
    outputs = both[py::int_(1)];
  }
  if (!py::isinstance<py::dict>(inputs) || !py::isinstance<py::dict>(outputs))
    throw py::type_error(label +
                         ": inputs and outputs are dicts of name: type (or affordflow.Port)");
  for (auto [k, spec] : py::reinterpret_borrow<py::dict>(inputs)) {
    const std::string name = py::str(k).cast<std::string>();
    const std::string type = py::isinstance<py::str>(spec) ? spec.cast<std::string>()
                                                           : attr_or(spec, "type", std::string());
    const std::string doc = attr_or(spec, "doc", std::string());
    const bool known = with_port_type(type, [&](auto tag) {
      using T = typename decltype(tag)::type;
      auto b = d.input<T>(name, doc);
      if (flag_of(spec, "optional")) b.make_optional();
      if (flag_of(spec, "collect")) b.make_collect();
      if (flag_of(spec, "fan_in")) b.allow_fan_in();
      const std::string frame = attr_or(spec, "frame", std::string());
      if (!frame.empty()) b.frame(frame);
      auto fields = fields_of(spec);
      if (!fields.empty()) b.fields(fields);
      if (!py::isinstance<py::str>(spec) && py::hasattr(spec, "queue") &&
          !spec.attr("queue").is_none())
        b.queue(spec.attr("queue").cast<size_t>());
    });
    if (!known)
      throw py::value_error(label + ": input '" + name + "': unknown port type '" + type + "' (" +
                            port_types_text() + ")");
  }
  for (auto [k, spec] : py::reinterpret_borrow<py::dict>(outputs)) {
    const std::string name = py::str(k).cast<std::string>();
    const std::string type = py::isinstance<py::str>(spec) ? spec.cast<std::string>()
                                                           : attr_or(spec, "type", std::string());
    const std::string doc = attr_or(spec, "doc", std::string());
    const std::string same_as = attr_or(spec, "same_as", std::string());
    const bool known = with_port_type(type, [&](auto tag) {
      using T = typename decltype(tag)::type;
      auto b = d.output<T>(name, doc);
      if (!same_as.empty()) b.same_type_as(same_as);
      const std::string frame = attr_or(spec, "frame", std::string());
      if (!frame.empty()) b.frame(frame);
      auto fields = fields_of(spec);
      if (!fields.empty()) b.fields(fields);
    });
    if (!known)
      throw py::value_error(label + ": output '" + name + "': unknown port type '" + type + "' (" +
                            port_types_text() + ")");
  }
}

// ---- the node ----------------------------------------------------------------------------

class PythonNode;

/// What process() gets as `ctx`; valid only during the call.
struct PyContext {
  ProcessContext* ctx = nullptr;
  PythonNode* node = nullptr;
  ProcessContext& live() const {
    if (!ctx) throw py::value_error("a node's ctx is used after its call returned");
    return *ctx;
  }
};

class PythonNode : public Node {
 public:
  PythonNode(py::object instance, NodeDecl decl, std::string label)
      : instance_(std::move(instance)), decl_(std::move(decl)), label_(std::move(label)) {
    columns_.resize(decl_.outputs().size());
  }
  ~PythonNode() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }

  Status open(const NodeEnvironment& env) override {
    py::gil_scoped_acquire gil;
    try {
      if (py::hasattr(instance_, "open")) instance_.attr("open")(env_dict(env));
    } catch (py::error_already_set& e) {
      return Status::Error(label_ + ".open raised:\n" + describe_exception(e));
    }
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override { return call("process", ctx); }
  Status finish(ProcessContext& ctx) override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(instance_, "finish")) return Status::Ok();
    return call("finish", ctx);
  }

  int input_index(const std::string& name) const {
    const int i = decl_.input_index(name);
    if (i < 0) throw py::key_error(label_ + " has no input '" + name + "'" + ports_hint(true));
    return i;
  }
  int output_index(const std::string& name) const {
    const int i = decl_.output_index(name);
    if (i < 0) throw py::key_error(label_ + " has no output '" + name + "'" + ports_hint(false));
    return i;
  }
  const NodeDecl& decl() const { return decl_; }
  ColumnsCache& columns(int output) { return columns_[static_cast<size_t>(output)]; }
  const std::string& label() const { return label_; }

  static py::dict env_dict(const NodeEnvironment& env) {
    py::dict d;
    d["name"] = env.name;
    d["type"] = env.type;
    d["graph_dir"] = env.graph_dir;
    d["run_dir"] = env.run_dir;
    d["threads"] = env.threads;
    return d;
  }

 private:
  Status call(const char* method, ProcessContext& ctx) {
    py::gil_scoped_acquire gil;
    auto pc = std::make_shared<PyContext>();
    pc->ctx = &ctx;
    pc->node = this;
    Status s;
    try {
      instance_.attr(method)(py::cast(pc));
    } catch (py::error_already_set& e) {
      s = Status::Error(label_ + "." + method + " raised:\n" + describe_exception(e));
    } catch (const std::exception& e) {
      s = Status::Error(label_ + "." + method + ": " + e.what());
    }
    pc->ctx = nullptr;
    return s;
  }
  std::string ports_hint(bool inputs) const {
    std::string s;
    if (inputs) {
      for (const auto& p : decl_.inputs()) s += (s.empty() ? "" : ", ") + p.name;
    } else {
      for (const auto& p : decl_.outputs()) s += (s.empty() ? "" : ", ") + p.name;
    }
    return " (" + (s.empty() ? std::string("none") : s) + ")";
  }

  py::object instance_;
  NodeDecl decl_;
  std::string label_;
  std::vector<ColumnsCache> columns_;
};

/// The keyword arguments of a class's constructor from checked parameter values.
py::dict kwargs_of(const ParamValues& values) {
  py::dict kw;
  for (const auto& [k, v] : values) kw[py::str(k)] = param_to_python(v);
  return kw;
}

std::unique_ptr<Node> create_node(py::handle cls, const ParamValues& class_values,
                                  const std::string& label) {
  py::gil_scoped_acquire gil;
  NodeDecl d;
  declare_ports(cls, class_values, label, d);
  py::object instance;
  try {
    instance = cls(**kwargs_of(class_values));
  } catch (py::error_already_set& e) {
    throw std::runtime_error(label + "(...) raised:\n" + describe_exception(e));
  }
  return std::make_unique<PythonNode>(std::move(instance), std::move(d), label);
}

/// A declaration that cannot fail (the loader calls declare() after validate() passed; a class
/// whose ports raise is reported by validate()).
NodeDecl declare_or_empty(py::handle cls, const ParamValues& values, const std::string& label) {
  NodeDecl d;
  try {
    declare_ports(cls, values, label, d);
  } catch (py::error_already_set&) {
    return NodeDecl();
  } catch (const std::exception&) {
    return NodeDecl();
  }
  return d;
}

std::string declare_problem(py::handle cls, const ParamValues& values, const std::string& label) {
  NodeDecl d;
  try {
    declare_ports(cls, values, label, d);
    if (py::hasattr(cls, "validate")) {
      py::dict params;
      for (const auto& [k, v] : values) params[py::str(k)] = param_to_python(v);
      py::object r = cls.attr("validate")(params);
      if (!r.is_none()) {
        std::string s = py::str(r).cast<std::string>();
        if (!s.empty()) return s;
      }
    }
  } catch (py::error_already_set& e) {
    return describe_exception(e);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

void register_class(const std::string& type, py::object cls) {
  const std::string label = class_label(cls);
  if (!py::hasattr(cls, "process"))
    throw py::type_error(label + " has no process(self, ctx) method");
  NodeTypeInfo info;
  info.name = type;
  info.params = params_of(cls, label);
  auto taken_by = [&]() -> py::object {  // the class registered under `type`, or None
    std::lock_guard lock(g_classes_mu);
    auto it = g_classes->find(type);
    return it == g_classes->end() ? py::object(py::none())
                                  : py::reinterpret_borrow<py::object>(it->second);
  };
  if (py::object other = taken_by(); !other.is_none()) {
    if (other.ptr() == cls.ptr()) return;  // the same class again: nothing to do
    throw py::value_error("node type '" + type + "' is already registered (by " +
                          class_label(other) + ")");
  }
  if (NodeRegistry::instance().find(type))
    throw py::value_error("node type '" + type + "' is already a node type of affordflow");
  ParamValues defaults;
  for (const auto& p : info.params) defaults[p.name] = p.default_value;
  {
    // The class's own checks, once, so a broken declaration is an error here and not later.
    NodeDecl d;
    declare_ports(cls, defaults, label, d);
    NodeTypeInfo probe;
    probe.name = type;
    probe.params = info.params;
    auto problems = check_decl(probe, d);
    if (!problems.empty()) {
      std::string s;
      for (const auto& p : problems) s += "\n  " + p;
      throw py::value_error(label + ": its declaration is not valid:" + s);
    }
  }
  {
    // Checked again and taken in one step: the Python code above may have let another thread
    // register the name meanwhile. No Python runs under the mutex.
    std::lock_guard lock(g_classes_mu);
    if (g_classes->count(type))
      throw py::value_error("node type '" + type + "' was registered by another thread meanwhile");
    (*g_classes)[type] = cls.inc_ref().ptr();  // held for the life of the process
  }
  info.declare = [type, label](const ParamValues& values) {
    py::gil_scoped_acquire gil;
    return declare_or_empty(class_of(type), values, label);
  };
  info.decl = info.declare(defaults);
  info.validate = [type, label](const ParamValues& values) {
    py::gil_scoped_acquire gil;
    return declare_problem(class_of(type), values, label);
  };
  info.create = [type, label](const ParamValues& values) {
    py::gil_scoped_acquire gil;
    return create_node(class_of(type), values, label);
  };
  NodeRegistry::instance().add(std::move(info));
}

// ---- the generic type `python`: a class named by module and class --------------------------

/// Classes found by module and class name, kept from the first look-up (when the graph loads, on
/// the caller's thread), so that building the run on the engine's thread imports nothing: an
/// import there would wait for the import lock of a caller that runs a graph while its own module
/// is being imported. Never freed, as g_classes.
std::mutex g_resolved_mu;
std::map<std::pair<std::string, std::string>, PyObject*>* g_resolved =
    new std::map<std::pair<std::string, std::string>, PyObject*>();

py::object cached_class(const std::string& module, const std::string& name) {
  std::lock_guard lock(g_resolved_mu);
  auto it = g_resolved->find({module, name});
  if (it == g_resolved->end()) return py::object();
  return py::reinterpret_borrow<py::object>(it->second);
}

void cache_class(const std::string& module, const std::string& name, const py::object& cls) {
  std::lock_guard lock(g_resolved_mu);
  auto& slot = (*g_resolved)[{module, name}];
  if (!slot) slot = cls.inc_ref().ptr();
}

struct ResolvedClass {
  py::object cls;
  std::string label;
  ParamValues values;  // the class's parameters: defaults, then args
  std::string error;
};

ResolvedClass resolve_class(const ParamValues& values) {
  ResolvedClass r;
  const std::string module = std::get<std::string>(values.at("module"));
  const std::string name = std::get<std::string>(values.at("class"));
  const std::string path = std::get<std::string>(values.at("path"));
  const auto& args = std::get<std::vector<std::string>>(values.at("args"));
  r.label = module + "." + name;
  try {
    if (!path.empty()) {
      py::list sys_path = py::module_::import("sys").attr("path");
      py::str p(path);
      if (!sys_path.contains(p)) sys_path.insert(0, p);
    }
    r.cls = cached_class(module, name);
    if (!r.cls) {
      py::object mod = py::module_::import(module.c_str());
      if (!py::hasattr(mod, name.c_str())) {
        r.error = "module '" + module + "' has no class '" + name + "'";
        return r;
      }
      r.cls = mod.attr(name.c_str());
      cache_class(module, name, r.cls);
    }
    auto infos = params_of(r.cls, r.label);
    for (const auto& p : infos) r.values[p.name] = p.default_value;
    for (const auto& a : args) {
      const size_t eq = a.find('=');
      if (eq == std::string::npos || eq == 0) {
        r.error = "args: '" + a + "' is not NAME=VALUE";
        return r;
      }
      const std::string key = a.substr(0, eq), text = a.substr(eq + 1);
      auto it = std::find_if(infos.begin(), infos.end(),
                             [&](const ParamInfo& p) { return p.name == key; });
      if (it == infos.end()) {
        std::vector<std::string> names;
        for (const auto& p : infos) names.push_back(p.name);
        std::string hint = nearest_name(key, names);
        r.error = "args: " + r.label + " has no parameter '" + key + "'" +
                  (hint.empty() ? "" : " (did you mean '" + hint + "'?)");
        return r;
      }
      // The value as YAML would read it, by the parameter's kind.
      py::object parsed;
      try {
        switch (it->kind) {
          case ParamKind::kBool:
            if (text != "true" && text != "false") throw py::value_error("true or false");
            parsed = py::bool_(text == "true");
            break;
          case ParamKind::kInt:
            parsed = py::int_(py::str(text));
            break;
          case ParamKind::kDouble:
            parsed = py::float_(py::module_::import("builtins").attr("float")(text));
            break;
          case ParamKind::kString:
            parsed = py::str(text);
            break;
          default:
            parsed = py::module_::import("json").attr("loads")(text);
            break;
        }
        ParamValue v = param_from_python(parsed, it->kind, "args: " + key);
        const std::string problem = check_param_value(*it, v);
        if (!problem.empty()) {
          r.error = "args: " + key + ": " + problem;
          return r;
        }
        r.values[key] = v;
      } catch (py::error_already_set& e) {
        r.error = "args: " + key + ": '" + text + "' is not a " + param_kind_name(it->kind) + " (" +
                  std::string(e.what()).substr(0, 200) + ")";
        return r;
      }
    }
  } catch (py::error_already_set& e) {
    r.error = "cannot load " + r.label + ":\n" + describe_exception(e);
  } catch (const std::exception& e) {
    r.error = "cannot load " + r.label + ": " + e.what();
  }
  return r;
}

struct GenericParams {
  std::string module;
  std::string class_name;
  std::string path;
  std::vector<std::string> args;
  template <class V>
  void visit(V& v) {
    v("module", module, "the Python module that defines the node class (importable)", non_empty());
    v("class", class_name, "the class (a subclass of affordflow.Node)", non_empty());
    v("path", path, "a directory put first on sys.path before the import (\"\": none)");
    v("args", args, "the class's parameters, as NAME=VALUE");
  }
};

void register_generic_type() {
  NodeTypeInfo info;
  info.name = "python";
  info.params = describe_params<GenericParams>();
  auto with_defaults_of = [](const ParamValues& values) {
    ParamValues v = values;
    for (const auto& p : describe_params<GenericParams>())
      if (!v.count(p.name)) v[p.name] = p.default_value;
    return v;
  };
  info.declare = [with_defaults_of](const ParamValues& given) {
    ParamValues values = with_defaults_of(given);
    if (std::get<std::string>(values["module"]).empty()) {
      NodeDecl d;
      d.doc(
           "A node written in Python: the class `class` of module `module` (a subclass of "
           "affordflow.Node); its ports are the class's. Runs when the graph is run from Python "
           "(affordflow.Graph), which holds the interpreter.")
          .category("python");
      return d;
    }
    py::gil_scoped_acquire gil;
    // A class found but given bad args still has its ports (validate reports the args once).
    ResolvedClass r = resolve_class(values);
    if (!r.cls) return NodeDecl();
    return declare_or_empty(r.cls, r.values, r.label);
  };
  info.decl = info.declare({});
  info.validate = [with_defaults_of](const ParamValues& given) -> std::string {
    py::gil_scoped_acquire gil;
    ResolvedClass r = resolve_class(with_defaults_of(given));
    if (!r.error.empty()) return r.error;
    return declare_problem(r.cls, r.values, r.label);
  };
  info.create = [with_defaults_of](const ParamValues& given) -> std::unique_ptr<Node> {
    py::gil_scoped_acquire gil;
    ResolvedClass r = resolve_class(with_defaults_of(given));
    if (!r.error.empty()) throw std::runtime_error(r.error);
    return create_node(r.cls, r.values, r.label);
  };
  NodeRegistry::instance().add(std::move(info));
}

}  // namespace

void register_python_nodes(py::module_& m) {
  if (!NodeRegistry::instance().find("python")) register_generic_type();

  py::class_<PyContext, std::shared_ptr<PyContext>>(
      m, "Context",
      "What a Python node's process(ctx) and finish(ctx) get: this firing's inputs, emit(), the "
      "timestamp, progress and the node's environment. Valid only during the call.")
      .def(
          "get",
          [](const PyContext& c, const std::string& port) {
            const Packet& p = c.live().packet(InputPort<AnyValue>{c.node->input_index(port)});
            if (p.empty())
              throw py::key_error("input '" + port +
                                  "' has no packet in this firing (has() tells)");
            return to_python(p);
          },
          py::arg("port"), "The value on an input in this firing (KeyError when it has none).")
      .def("__getitem__",
           [](const PyContext& c, const std::string& port) {
             const Packet& p = c.live().packet(InputPort<AnyValue>{c.node->input_index(port)});
             if (p.empty())
               throw py::key_error("input '" + port +
                                   "' has no packet in this firing (has() tells)");
             return to_python(p);
           })
      .def(
          "has",
          [](const PyContext& c, const std::string& port) {
            return !c.live().packet(InputPort<AnyValue>{c.node->input_index(port)}).empty();
          },
          py::arg("port"))
      .def(
          "stamp",
          [](const PyContext& c, const std::string& port) {
            return c.live().packet(InputPort<AnyValue>{c.node->input_index(port)}).timestamp_ns;
          },
          py::arg("port"), "The timestamp (ns) of the packet on an input.")
      .def(
          "collected",
          [](const PyContext& c, const std::string& port) {
            py::list out;
            for (const Packet& p :
                 c.live().collected(InputPort<AnyValue>{c.node->input_index(port)}))
              out.append(to_python(p));
            return out;
          },
          py::arg("port"), "Every value a collect input gathered, in arrival order.")
      .def(
          "emit",
          [](PyContext& c, const std::string& port, py::handle value, py::object timestamp) {
            ProcessContext& ctx = c.live();
            const int index = c.node->output_index(port);
            const OutputPortDecl& decl = c.node->decl().outputs()[static_cast<size_t>(index)];
            const int64_t ts = timestamp.is_none() ? ctx.timestamp() : timestamp.cast<int64_t>();
            const std::string type = decl.same_as.empty() ? decl.type : std::string(kAnyType);
            Packet p = from_python(value, type, ts, c.node->label() + ": emit('" + port + "')",
                                   &c.node->columns(index));
            ctx.emit(OutputPort<AnyValue>{index}, std::move(p));
          },
          py::arg("port"), py::arg("value"), py::arg("timestamp") = py::none(),
          "Sends a value on an output, at `timestamp` (ns) or this firing's.")
      .def_property_readonly("timestamp", [](const PyContext& c) { return c.live().timestamp(); })
      .def_property_readonly("stop_requested",
                             [](const PyContext& c) { return c.live().stop_requested(); })
      .def(
          "end_of_stream", [](PyContext& c) { c.live().end_of_stream(); },
          "Sources: no more values will come from this node.")
      .def(
          "report_progress",
          [](PyContext& c, const std::string& stage, double fraction) {
            c.live().report_progress(stage, fraction);
          },
          py::arg("stage"), py::arg("fraction"))
      .def_property_readonly(
          "env", [](const PyContext& c) { return PythonNode::env_dict(c.live().env()); })
      .def(
          "read_path",
          [](const PyContext& c, const std::string& p) { return c.live().env().read_path(p); },
          py::arg("path"), "A path the node reads, relative to its graph file.")
      .def(
          "write_path",
          [](const PyContext& c, const std::string& p) {
            try {
              return c.live().env().write_path(p);
            } catch (const std::runtime_error& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("path"),
          "A path the node writes, inside the run directory (ValueError outside).");

  m.def(
      "_register_node",
      [](const std::string& type, py::object cls) { register_class(type, std::move(cls)); },
      py::arg("type"), py::arg("cls"));
}

}  // namespace affordflow::python

// The compiled part of the Python package `affordflow` (python/affordflow/__init__.py re-exports
// it). Importing it links every node library of this build, so graphs run from Python have the
// same node types as `affordflow run`.
#include <pybind11/stl.h>

#include "affordflow/engine/registry.h"
#include "convert.h"
#include "module.h"

namespace affordflow::python {

namespace {
// Borrowed: sys.modules holds the module for the life of the interpreter (a py::object here would
// be released by a static destructor after the interpreter is gone).
PyObject* g_module = nullptr;
}  // namespace

py::object module_attr(const char* name) {
  return py::reinterpret_borrow<py::object>(g_module).attr(name);
}

}  // namespace affordflow::python

PYBIND11_MODULE(_affordflow, m) {
  using namespace affordflow;
  using namespace affordflow::python;
  g_module = m.ptr();
  m.doc() = "affordflow's engine, types and algorithms (see the package affordflow)";
  m.attr("__version__") = AFFORDFLOW_VERSION;
  // The exceptions: GraphError for graphs that do not load or validate (its `diagnostics` list
  // the problems), RunError for runs that fail (its `result` is the RunResult).
  py::object value_error = py::reinterpret_borrow<py::object>(PyExc_ValueError);
  py::object runtime_error = py::reinterpret_borrow<py::object>(PyExc_RuntimeError);
  m.attr("GraphError") = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("affordflow.GraphError",
                                "A graph file that does not load or validate; `diagnostics` "
                                "lists every problem (file, line, column, code, message).",
                                value_error.ptr(), nullptr));
  m.attr("RunError") = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("affordflow.RunError",
                                "A run that failed: the message names the node, its type and "
                                "the packet's timestamp; `result` is the RunResult.",
                                runtime_error.ptr(), nullptr));
  register_types(m);
  register_graph_api(m);
  register_python_nodes(m);
#ifdef AFFORDFLOW_PY_ALGORITHMS
  register_algorithms(m);
  {
    py::module_ algorithms = m.attr("algorithms");
    register_learning_api(algorithms);
  }
#endif
  m.def(
      "node_types",
      []() {
        py::list out;
        for (const NodeTypeInfo* info : NodeRegistry::instance().all()) {
          py::dict d;
          d["name"] = info->name;
          d["doc"] = info->decl.doc();
          d["category"] = info->decl.category();
          py::list ins, outs, params;
          for (const auto& in : info->decl.inputs())
            ins.append(py::make_tuple(in.name, in.type, in.doc));
          for (const auto& o : info->decl.outputs())
            outs.append(
                py::make_tuple(o.name, o.same_as.empty() ? o.type : "same as " + o.same_as, o.doc));
          for (const auto& p : info->params)
            params.append(py::make_tuple(p.name, param_kind_name(p.kind),
                                         param_value_text(p.default_value), p.doc));
          d["inputs"] = ins;
          d["outputs"] = outs;
          d["params"] = params;
          out.append(d);
        }
        return out;
      },
      "Every registered node type, as `affordflow nodes` lists them: name, doc, category, "
      "inputs and outputs (name, type, doc), params (name, kind, default, doc).");
}

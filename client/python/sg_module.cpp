// import sg: sg::Client for Python (docs/CLIENT.md "Python"). Durations are
// seconds (float; None: forever); every call releases the GIL while it waits,
// and on_change's callbacks run in poll(), taking the GIL to call Python.

#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "sg/client.hpp"

namespace py = pybind11;

namespace {

std::chrono::milliseconds millis(std::optional<double> seconds) {
  if (!seconds || !std::isfinite(*seconds)) return sg::Client::kForever;
  if (*seconds <= 0) return std::chrono::milliseconds(0);
  return std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(*seconds * 1000)));
}

std::string repr(const sg::Answer& a) {
  std::ostringstream s;
  s << "<sg.Answer " << (a.understood ? (a.holds ? "holds" : "does not hold") : "not understood")
    << " at event " << a.event_number << ">";
  return s.str();
}

}  // namespace

PYBIND11_MODULE(sg, m) {
  m.doc() = "sg's client: checks, waits and watches of a live cell (docs/CLIENT.md)";
  py::register_exception<sg::ClientError>(m, "ClientError", PyExc_RuntimeError);

  py::class_<sg::Literal>(m, "Literal")
      .def_readonly("text", &sg::Literal::text)
      .def_readonly("holds", &sg::Literal::holds)
      .def("__repr__", [](const sg::Literal& l) { return "<sg.Literal " + l.text + (l.holds ? " true>" : " false>"); });

  py::class_<sg::Reason>(m, "Reason")
      .def_readonly("atom", &sg::Reason::atom)
      .def_readonly("must_hold", &sg::Reason::must_hold)
      .def_readonly("why", &sg::Reason::why)
      .def("__repr__", [](const sg::Reason& r) { return "<sg.Reason " + r.atom + ": " + r.why + ">"; });

  py::class_<sg::Answer>(m, "Answer")
      .def_readonly("understood", &sg::Answer::understood)
      .def_readonly("error", &sg::Answer::error)
      .def_readonly("holds", &sg::Answer::holds)
      .def_readonly("event_number", &sg::Answer::event_number)
      .def_readonly("oldest_event_number", &sg::Answer::oldest_event_number)
      .def_readonly("newest_event_number", &sg::Answer::newest_event_number)
      .def_readonly("variables", &sg::Answer::variables)
      .def_readonly("bindings", &sg::Answer::bindings)
      .def_readonly("binding_count", &sg::Answer::binding_count)
      .def_readonly("nearest", &sg::Answer::nearest)
      .def_readonly("literals", &sg::Answer::literals)
      .def_readonly("missing", &sg::Answer::missing)
      .def_readonly("present", &sg::Answer::present)
      .def_readonly("warnings", &sg::Answer::warnings)
      .def_readonly("reasons", &sg::Answer::reasons)
      .def_readonly("explanation", &sg::Answer::explanation)
      .def("__bool__", [](const sg::Answer& a) { return a.understood && a.holds; })
      .def("__repr__", &repr);

  py::class_<sg::Client>(m, "Client")
      .def(py::init<const std::string&, const std::optional<std::filesystem::path>&>(), py::arg("cell"),
           py::arg("dds_config") = py::none())
      .def_property_readonly("cell", &sg::Client::cell)
      .def(
          "wait_for_service",
          [](sg::Client& c, double timeout) { return c.wait_for_service(millis(timeout)); }, py::arg("timeout"),
          py::call_guard<py::gil_scoped_release>())
      .def("check", &sg::Client::check, py::arg("condition"), py::arg("event") = 0,
           py::call_guard<py::gil_scoped_release>())
      .def("check_action", &sg::Client::check_action, py::arg("action"), py::arg("args") = std::vector<std::string>{},
           py::arg("post") = false, py::arg("event") = 0, py::call_guard<py::gil_scoped_release>())
      .def(
          "wait_for",
          [](sg::Client& c, const std::string& condition, std::optional<double> timeout) {
            return c.wait_for(condition, millis(timeout), [] {
              const py::gil_scoped_acquire gil;
              return PyErr_CheckSignals() == 0;  // Ctrl-C ends the wait
            });
          },
          py::arg("condition"), py::arg("timeout") = py::none(), py::call_guard<py::gil_scoped_release>())
      .def(
          "wait_for_action",
          [](sg::Client& c, const std::string& action, const std::vector<std::string>& args, bool post,
             std::optional<double> timeout, std::optional<std::uint64_t> from_event) {
            return c.wait_for_action(action, args, post, millis(timeout), from_event);
          },
          py::arg("action"), py::arg("args") = std::vector<std::string>{}, py::arg("post") = false,
          py::arg("timeout") = py::none(), py::arg("from_event") = py::none(), py::call_guard<py::gil_scoped_release>())
      .def(
          "on_change",
          [](sg::Client& c, const std::string& name, const std::string& condition, py::function callback) {
            // The client copies and drops the callback without the GIL: it
            // holds a shared pointer, whose last owner takes the GIL to let go.
            const std::shared_ptr<py::function> f(new py::function(std::move(callback)), [](py::function* p) {
              const py::gil_scoped_acquire gil;
              delete p;
            });
            return c.on_change(name, condition, [f](bool holds, std::uint64_t event) {
              const py::gil_scoped_acquire gil;  // poll() calls back without it
              (*f)(holds, event);
            });
          },
          py::arg("name"), py::arg("condition"), py::arg("callback"))
      .def("remove_watch", &sg::Client::remove_watch, py::arg("name"), py::call_guard<py::gil_scoped_release>())
      .def(
          "poll", [](sg::Client& c, double timeout) { return c.poll(millis(timeout)); }, py::arg("timeout") = 0.0,
          py::call_guard<py::gil_scoped_release>());
}

// Python bindings (module xenocan._native).  Blocking calls release the GIL;
// callbacks take it on the interface's callback thread, never on its I/O thread.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "xenocan/codec.hpp"
#include "xenocan/interface.hpp"
#include "xenocan/memory_transport.hpp"
#include "xenocan/protocol.hpp"
#include "xenocan/transport.hpp"

namespace py = pybind11;
using namespace xenocan;

namespace {

Frame make_frame(uint32_t id, const py::object& data, bool extended, bool remote, bool error) {
  std::string s = py::bytes(data);  // bytes, bytearray, a list of ints ...
  Frame f(id, reinterpret_cast<const uint8_t*>(s.data()), s.size(), extended);
  f.remote = remote;
  f.error = error;
  return f;
}

py::bytes frame_data(const Frame& f) {
  return py::bytes(reinterpret_cast<const char*>(f.data.data()), f.dlc);
}

// Deleting a running interface joins threads that may need the GIL.
struct ReleaseGilDelete {
  void operator()(XenoInterface* p) const {
    py::gil_scoped_release release;
    delete p;
  }
};

// Owns a Python callable; takes the GIL to drop it (the interface may be
// destroyed with the GIL released, see ReleaseGilDelete).
struct PyCallable {
  py::function f;
  explicit PyCallable(py::function fn) : f(std::move(fn)) {}
  ~PyCallable() {
    py::gil_scoped_acquire gil;
    f = py::function();
  }
};

template <typename T>
std::function<void(const T&)> guarded(py::function fn, const char* what) {
  auto cb = std::make_shared<PyCallable>(std::move(fn));
  return [cb, what](const T& value) {
    py::gil_scoped_acquire gil;
    try {
      cb->f(value);
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable(what);  // prints the traceback; the loop goes on
      throw std::runtime_error("callback raised");
    }
  };
}

// A contiguous enum 0..last whose names a function gives (static strings).
template <typename E>
void bind_enum(py::module_& m, const char* name, E last, const char* (*names)(E)) {
  py::enum_<E> e(m, name);
  for (int i = 0; i <= static_cast<int>(last); ++i) e.value(names(static_cast<E>(i)), static_cast<E>(i));
}

}  // namespace

PYBIND11_MODULE(_native, m) {
  m.doc() = "xenocan C++ core: frames, transports, the Xeno codec and protocol engine";
  register_builtin_transports();

  py::class_<Frame>(m, "Frame", "A classic CAN frame (11- or 29-bit id, 0..8 data bytes).")
      .def(py::init(&make_frame), py::arg("can_id"), py::arg("data") = py::bytes(), py::arg("extended") = false,
           py::arg("remote") = false, py::arg("error") = false)
      .def_readonly("can_id", &Frame::id)
      .def_readonly("extended", &Frame::extended)
      .def_readonly("remote", &Frame::remote)
      .def_readonly("error", &Frame::error)
      .def_readonly("dlc", &Frame::dlc)
      .def_property_readonly("data", &frame_data)
      .def("to_wire", [](const Frame& f) {
        Wire w = to_wire(f);
        return py::bytes(reinterpret_cast<const char*>(w.data()), w.size());
      }, "The 16-byte struct can_frame.")
      .def_static("from_wire", [](const py::bytes& b) {
        std::string s = b;
        auto f = from_wire(reinterpret_cast<const uint8_t*>(s.data()), s.size());
        if (!f) throw py::value_error("not a 16-byte struct can_frame with dlc <= 8 (" + std::to_string(s.size()) + " bytes)");
        return *f;
      })
      .def("__eq__", &Frame::operator==, py::is_operator())
      .def("__hash__", [](const Frame& f) { return py::hash(py::make_tuple(f.id, f.extended, frame_data(f))); })
      .def("__str__", &Frame::str)
      .def("__repr__", [](const Frame& f) { return "xenocan.Frame(" + f.str() + ")"; });

  py::enum_<Received::Status>(m, "ReceiveStatus")
      .value("frame", Received::Status::frame)
      .value("timeout", Received::Status::timeout)
      .value("malformed", Received::Status::malformed)
      .value("rejected", Received::Status::rejected)
      .value("error", Received::Status::error);
  py::class_<Received>(m, "Received")
      .def_readonly("status", &Received::status)
      .def_readonly("frame", &Received::frame)
      .def_readonly("error", &Received::error);

  py::class_<Transport, std::shared_ptr<Transport>>(m, "Transport", "A frame transport; open one with open_transport(url).")
      .def("send", &Transport::send, py::arg("frame"), py::call_guard<py::gil_scoped_release>())
      .def("receive", &Transport::receive, py::arg("timeout") = 0.0, py::call_guard<py::gil_scoped_release>())
      .def("reopen", &Transport::reopen, py::call_guard<py::gil_scoped_release>())
      .def("close", &Transport::close)
      .def_property_readonly("is_open", &Transport::is_open)
      .def_property_readonly("url", &Transport::url)
      .def_property_readonly("last_error", &Transport::last_error)
      .def_property_readonly("frames_dropped", &Transport::frames_dropped,
                             "frames lost before this reader read them (a full queue); 0 where unknown");
  m.def("open_transport", [](const std::string& url, bool require_open) {
    return std::shared_ptr<Transport>(open_transport(url, require_open));
  }, py::arg("url"), py::arg("require_open") = true,
        "Open socketcan://IFACE, udp://HOST:PORT[?peer=HOST:PORT] or memory://NAME.");
  m.def("transport_schemes", &transport_schemes);
  m.def("set_memory_bus_down", &set_memory_bus_down, py::arg("name"), py::arg("down"));

  py::class_<Profile>(m, "Profile", "Chair profile: ids, layouts, timings (defaults: the Xeno).")
      .def(py::init<>())
      .def("validate", &Profile::validate)
      .def("copy", [](const Profile& p) { return Profile(p); })
#define XF(name) .def_readwrite(#name, &Profile::name)
      XF(name) XF(joystick_active_id) XF(joystick_redirected_id) XF(joystick_tail) XF(sdo_id)
      XF(sdo_redirect_prefix) XF(gear_button_id) XF(gear_button_payload) XF(gear_report_id)
      XF(gear_report_byte) XF(max_gear) XF(light_button_id) XF(horn_id) XF(horn_byte)
      XF(horn_pressed_value) XF(battery_id) XF(indicators_id) XF(indicators_byte)
      XF(left_blinker_mask) XF(right_blinker_mask) XF(hazard_mask) XF(nmt_id) XF(nmt_start_prefix)
      XF(keep_alive_frames) XF(keep_alive_period) XF(autonomous_gear) XF(allow_reverse)
      XF(start_stopped) XF(command_timeout) XF(horn_release) XF(gear_settle) XF(gear_press_retry)
      XF(redirect_retry) XF(bus_silence_timeout) XF(reconnect_period) XF(status_period)
#undef XF
      ;

  // Names come from kind_name()/event_name(), so C++ and Python spell them alike.
  bind_enum<Kind>(m, "Kind", Kind::malformed, &kind_name);
  py::class_<Decoded>(m, "Decoded")
#define XD(name) .def_readonly(#name, &Decoded::name)
      XD(kind) XD(reason) XD(angular) XD(linear) XD(redirect) XD(new_id) XD(gear) XD(pressed)
      XD(battery_percent) XD(battery_voltage) XD(charger_attached) XD(indicators_raw)
      XD(left_blinker) XD(right_blinker) XD(hazard) XD(start)
#undef XD
      .def("__repr__", [](const Decoded& d) { return std::string("<Decoded ") + kind_name(d.kind) + ">"; });

  py::class_<Codec>(m, "Codec", "Encode/decode every frame of a chair profile (both directions).")
      .def(py::init<Profile>(), py::arg("profile") = Profile())
      .def_property_readonly("profile", &Codec::profile)
      .def("decode", &Codec::decode, py::arg("frame"))
      .def("kind_of", &Codec::kind_of, py::arg("can_id"))
      .def("joystick", &Codec::joystick, py::arg("can_id"), py::arg("angular"), py::arg("linear"))
      .def("sdo_redirect", &Codec::sdo_redirect, py::arg("new_id"))
      .def("gear_button", &Codec::gear_button)
      .def("gear_report", &Codec::gear_report, py::arg("gear"))
      .def("light_button", &Codec::light_button)
      .def("horn", &Codec::horn, py::arg("pressed"))
      .def("battery", &Codec::battery, py::arg("percent"), py::arg("voltage"), py::arg("charger_attached"))
      .def("indicators", &Codec::indicators, py::arg("left"), py::arg("right"), py::arg("hazard"))
      .def("nmt_start", &Codec::nmt_start);

  py::class_<Status>(m, "Status", "A snapshot of the chair and the bus (the XenoStatus fields and more).")
#define XS(name) .def_readonly(#name, &Status::name)
      XS(stamp) XS(gear) XS(stopped) XS(autonomous_mode_enabled) XS(battery_percentage)
      XS(battery_voltage) XS(charger_attached) XS(light_on) XS(hazard_light_on) XS(left_blinker_on)
      XS(right_blinker_on) XS(indicators_raw) XS(can_connected) XS(can_transfer_error)
      XS(frames_received) XS(frames_malformed) XS(frames_unknown) XS(frames_sent) XS(send_errors)
      XS(reconnects) XS(error_frames) XS(stop_input) XS(command_fresh) XS(joystick_redirected) XS(gear_settling)
      XS(user_angular) XS(user_linear) XS(command_angular) XS(command_linear)
#undef XS
      ;

  bind_enum<EventKind>(m, "EventKind", EventKind::gear_button, &event_name);
  py::class_<Event>(m, "Event")
      .def_readonly("kind", &Event::kind)
      .def_readonly("value", &Event::value)
      .def_readonly("stamp", &Event::stamp)
      .def_readonly("text", &Event::text)
      .def_readonly("angular", &Event::angular)
      .def_readonly("linear", &Event::linear)
      .def("__repr__", [](const Event& e) {
        return std::string("<Event ") + event_name(e.kind) + " " + std::to_string(e.value) +
               (e.text.empty() ? "" : " " + e.text) + ">";
      });

  py::class_<XenoProtocol>(m, "XenoProtocol", "The protocol state machine; time `now` in seconds is passed in.")
      .def(py::init<Profile>(), py::arg("profile") = Profile())
      .def("on_frame", &XenoProtocol::on_frame, py::arg("frame"), py::arg("now"))
      .def("on_garbage", &XenoProtocol::on_garbage, py::arg("now"))
      .def("on_tick", &XenoProtocol::on_tick, py::arg("now"))
      .def("on_sent", &XenoProtocol::on_sent, py::arg("ok"), py::arg("error"), py::arg("now"))
      .def("on_receive_error", &XenoProtocol::on_receive_error, py::arg("error"), py::arg("now"))
      .def("on_transport_open", &XenoProtocol::on_transport_open, py::arg("open"), py::arg("now"))
      .def("set_command", &XenoProtocol::set_command, py::arg("angular"), py::arg("linear"), py::arg("now"))
      .def("set_stop", &XenoProtocol::set_stop, py::arg("stop"))
      .def("shutdown_frames", &XenoProtocol::shutdown_frames)
      .def("status", &XenoProtocol::status, py::arg("now"))
      .def("take_events", &XenoProtocol::take_events)
      .def_property_readonly("codec", &XenoProtocol::codec, py::return_value_policy::reference_internal);

  py::class_<XenoInterface, std::unique_ptr<XenoInterface, ReleaseGilDelete>>(
      m, "XenoInterface", "The protocol engine running on a transport in its own threads.")
      .def(py::init<std::shared_ptr<Transport>, Profile>(), py::arg("transport"), py::arg("profile") = Profile())
      .def("start", &XenoInterface::start, py::call_guard<py::gil_scoped_release>())
      .def("stop", &XenoInterface::stop, py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("running", &XenoInterface::running)
      .def("set_command", &XenoInterface::set_command, py::arg("angular"), py::arg("linear"),
           py::call_guard<py::gil_scoped_release>(),
           "Command in [-1, 1] (+ = left, + = forward), obeyed only when autonomous and fresh.")
      .def("set_stop", &XenoInterface::set_stop, py::arg("stop"), py::call_guard<py::gil_scoped_release>())
      .def("status", &XenoInterface::status, py::call_guard<py::gil_scoped_release>())
      .def("on_status", [](XenoInterface& x, py::function cb) {
        x.on_status(guarded<Status>(std::move(cb), "xenocan status callback"));
      })
      .def("on_event", [](XenoInterface& x, py::function cb) {
        x.on_event(guarded<Event>(std::move(cb), "xenocan event callback"));
      })
      .def_property_readonly("callback_errors", &XenoInterface::callback_errors)
      .def_property_readonly("callbacks_dropped", &XenoInterface::callbacks_dropped)
      .def_static("now", &XenoInterface::now, "the monotonic clock [s]")
      .def("set_time", &XenoInterface::set_time, py::arg("t"),
           "simulated time [s]: from now on the protocol's clock (a simulator's /clock)")
      .def("time", &XenoInterface::time, "the protocol's clock now [s]");
}

// pybind11 module omnicam._native: numpy in, numpy out, the GIL released
// while C++ runs.  Argument checking that needs to name things for users
// lives in the Python wrappers (omnicam.vca, omnicam.lbp, ...); this layer
// still refuses anything that could make the C++ read out of bounds.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>

#include "lbp.hpp"
#include "off_route.hpp"
#include "remap.hpp"
#include "vca.hpp"

namespace py = pybind11;
using namespace omnicam;

namespace {

// Equivalence, not identity: an array decoded from a message carries a
// byte-order-tagged dtype ('<u2') that equals the native one but is another
// object.  A non-native byte order is not equivalent and stays refused.
template <typename T>
bool has_dtype(const py::array& a) {
  return py::isinstance<py::array_t<T>>(a);
}

Images view(const py::array& a, size_t expect_ndim) {
  if (size_t(a.ndim()) != expect_ndim) throw std::invalid_argument("wrong number of dimensions");
  if (!(a.flags() & py::array::c_style)) throw std::invalid_argument("array must be C-contiguous");
  Images im{a.data(), Dtype::U8, 1, 0, 0};
  if (has_dtype<uint8_t>(a)) im.dtype = Dtype::U8;
  else if (has_dtype<uint16_t>(a)) im.dtype = Dtype::U16;
  else if (has_dtype<float>(a)) im.dtype = Dtype::F32;
  else throw std::invalid_argument("dtype must be uint8, uint16 or float32");
  if (expect_ndim == 3) im.count = size_t(a.shape(0));
  im.height = size_t(a.shape(expect_ndim - 2));
  im.width = size_t(a.shape(expect_ndim - 1));
  return im;
}

py::tuple py_localize(const py::array& query, const py::array& memory, const std::string& idf_name,
                      unsigned threads, bool with_curves, size_t block_bytes, size_t pixels) {
  const Idf idf = parse_idf(idf_name);
  const Images q = view(query, 2), m = view(memory, 3);
  if (q.dtype != m.dtype) throw std::invalid_argument("query and memory dtypes differ");
  if (q.height != m.height || q.width != m.width) throw std::invalid_argument("query and memory sizes differ");
  if (q.height == 0 || q.width == 0 || m.count == 0) throw std::invalid_argument("empty images or memory");
  if (pixels != 0 && pixels < q.height * q.width) throw std::invalid_argument("pixels is below H * W");
  py::array_t<double> D(m.count);
  py::array_t<int64_t> S(m.count);
  py::array_t<double> C;
  double* curves = nullptr;
  if (with_curves) {
    C = py::array_t<double>({m.count, m.width});
    curves = C.mutable_data();
  }
  double* d = D.mutable_data();
  int64_t* s = S.mutable_data();
  {
    py::gil_scoped_release release;
    localize(q, m, idf, threads, s, d, curves, block_bytes, pixels);
  }
  if (with_curves) return py::make_tuple(D, S, C);
  return py::make_tuple(D, S);
}

// omnicam.off_route.off_route_directions after its checks and conversions:
// (tx, tx_front, tx_back, votes_front, votes_back), one entry per snapshot.
py::tuple py_off_route(const py::array& current, const py::array& snapshots,
                       const py::array_t<int64_t, py::array::c_style | py::array::forcecast>& shifts,
                       const std::string& idf_name, size_t half, size_t max_delta, double ratio_threshold,
                       unsigned threads) {
  const Idf idf = parse_idf(idf_name);
  if (current.ndim() != 2 || snapshots.ndim() != 3) throw std::invalid_argument("need an (H, W) view and (N, H, W) snapshots");
  if (!(current.flags() & py::array::c_style) || !(snapshots.flags() & py::array::c_style))
    throw std::invalid_argument("arrays must be C-contiguous");
  if (!current.dtype().is(snapshots.dtype()) && !current.dtype().equal(snapshots.dtype()))
    throw std::invalid_argument("view and snapshot dtypes differ");
  const size_t count = size_t(snapshots.shape(0)), h = size_t(current.shape(0)), w = size_t(current.shape(1));
  if (size_t(snapshots.shape(1)) != h || size_t(snapshots.shape(2)) != w)
    throw std::invalid_argument("view and snapshot sizes differ");
  if (shifts.ndim() != 1 || size_t(shifts.shape(0)) != count) throw std::invalid_argument("need one shift per snapshot");
  if (!(ratio_threshold > 0 && ratio_threshold <= 1)) throw std::invalid_argument("ratio_threshold must be in (0, 1]");
  OffRouteDtype dtype;
  if (has_dtype<uint8_t>(current)) dtype = OffRouteDtype::U8;
  else if (has_dtype<uint16_t>(current)) dtype = OffRouteDtype::U16;
  else if (has_dtype<uint32_t>(current)) dtype = OffRouteDtype::U32;
  else if (has_dtype<uint64_t>(current)) dtype = OffRouteDtype::U64;
  else if (has_dtype<float>(current)) dtype = OffRouteDtype::F32;
  else throw std::invalid_argument("dtype must be uint8, uint16, uint32, uint64 or float32");
  py::array_t<double> tx(count), tf(count), tb(count);
  py::array_t<int64_t> vf(count), vb(count);
  const OffRouteOut out{tx.mutable_data(), tf.mutable_data(), tb.mutable_data(), vf.mutable_data(), vb.mutable_data()};
  const OffRouteParams params{half, max_delta, ratio_threshold};
  const void *c = current.data(), *s = snapshots.data();
  const int64_t* sh = shifts.data();
  {
    py::gil_scoped_release release;
    off_route_batch(c, s, dtype, count, h, w, sh, idf, params, threads, out);
  }
  return py::make_tuple(tx, tf, tb, vf, vb);
}

py::array py_lbp(const py::array_t<double, py::array::c_style | py::array::forcecast>& image, int points,
                 double radius, const std::string& kind_name) {
  const LbpKind kind = parse_lbp_kind(kind_name);
  if (image.ndim() != 2) throw std::invalid_argument("image must be 2-D");
  if (points < 2 || points > 16) throw std::invalid_argument("points must be in [2, 16]");
  if (!(radius > 0)) throw std::invalid_argument("radius must be > 0");
  const size_t h = size_t(image.shape(0)), w = size_t(image.shape(1));
  if (h == 0 || w == 0) throw std::invalid_argument("empty image");
  const double* src = image.data();
  if (lbp_max_label(points, kind) <= 255) {
    py::array_t<uint8_t> out({h, w});
    uint8_t* o = out.mutable_data();
    py::gil_scoped_release release;
    lbp(src, h, w, points, radius, kind, o);
    return out;
  }
  if (lbp_max_label(points, kind) > 65535) throw std::invalid_argument("u2 labels need points <= 15");
  py::array_t<uint16_t> out({h, w});
  uint16_t* o = out.mutable_data();
  py::gil_scoped_release release;
  lbp(src, h, w, points, radius, kind, o);
  return out;
}

template <typename T>
py::array plan_apply(const RemapPlan& plan, const py::array& image) {
  const size_t ch = image.ndim() == 3 ? size_t(image.shape(2)) : 1;
  std::vector<py::ssize_t> shape{py::ssize_t(plan.out_h()), py::ssize_t(plan.out_w())};
  if (image.ndim() == 3) shape.push_back(py::ssize_t(ch));
  py::array_t<T> out(shape);
  const T* src = static_cast<const T*>(image.data());
  T* o = out.mutable_data();
  py::gil_scoped_release release;
  plan.apply(src, ch, o);
  return out;
}

py::array py_plan_apply(const RemapPlan& plan, const py::array& image) {
  if (image.ndim() != 2 && image.ndim() != 3) throw std::invalid_argument("image must be (H, W) or (H, W, C)");
  if (!(image.flags() & py::array::c_style)) throw std::invalid_argument("image must be C-contiguous");
  if (size_t(image.shape(0)) != plan.src_h() || size_t(image.shape(1)) != plan.src_w())
    throw std::invalid_argument("image size differs from the one the remap plan was made for");
  if (has_dtype<uint8_t>(image)) return plan_apply<uint8_t>(plan, image);
  if (has_dtype<float>(image)) return plan_apply<float>(plan, image);
  throw std::invalid_argument("image dtype must be uint8 or float32");
}

std::unique_ptr<RemapPlan> make_plan(const py::array_t<float, py::array::c_style | py::array::forcecast>& mx,
                                     const py::array_t<float, py::array::c_style | py::array::forcecast>& my,
                                     size_t src_h, size_t src_w) {
  if (mx.ndim() != 2 || my.ndim() != 2 || mx.shape(0) != my.shape(0) || mx.shape(1) != my.shape(1))
    throw std::invalid_argument("map_x and map_y must be 2-D arrays of one shape");
  if (src_h == 0 || src_w == 0 || (src_h + 2) * (src_w + 2) > 0xffffffffull)
    throw std::invalid_argument("bad source image size");
  return std::make_unique<RemapPlan>(mx.data(), my.data(), size_t(mx.shape(0)), size_t(mx.shape(1)), src_h, src_w);
}

}  // namespace

PYBIND11_MODULE(_native, m) {
  m.doc() = "C++17 kernels of omnicam (VCA, LBP, remapping); use the Python modules omnicam.vca etc.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("localize", &py_localize, py::arg("query"), py::arg("memory"), py::arg("idf"), py::arg("threads") = 1,
        py::arg("curves") = false, py::arg("block_bytes") = size_t(16) << 20, py::arg("pixels") = size_t(0),
        "(D, S[, curves]) of an (H, W) query against an (N, H, W) memory; see omnicam.vca.localize.");
  m.def("off_route", &py_off_route, py::arg("current"), py::arg("snapshots"), py::arg("shifts"), py::arg("idf"),
        py::arg("half"), py::arg("max_delta"), py::arg("ratio_threshold"), py::arg("threads") = 1,
        "(tx, tx_front, tx_back, votes_front, votes_back) per snapshot; see omnicam.off_route.off_route_directions.");
  m.def("lbp", &py_lbp, py::arg("image"), py::arg("points"), py::arg("radius"), py::arg("kind"));
  m.def("lbp_label_table", [](int points, const std::string& kind) {
    if (points < 2 || points > 16) throw std::invalid_argument("points must be in [2, 16]");
    return lbp_label_table(points, parse_lbp_kind(kind));
  });
  m.def("lbp_max_label", [](int points, const std::string& kind) {
    return lbp_max_label(points, parse_lbp_kind(kind));
  });
  py::class_<RemapPlan>(m, "RemapPlan", "bilinear sampling plan of one remap table (omnicam.unwrap)")
      .def(py::init(&make_plan), py::arg("map_x"), py::arg("map_y"), py::arg("src_height"), py::arg("src_width"))
      .def("apply", &py_plan_apply, py::arg("image"))
      .def_property_readonly("output_shape", [](const RemapPlan& p) { return py::make_tuple(p.out_h(), p.out_w()); });
  m.def("simd_levels", &simd_levels, "instruction-set paths this CPU can run, best last");
  m.def("simd_level", &simd_level, "the path in use");
  m.def("set_simd_level", &set_simd_level, py::arg("level"),
        "use 'scalar', 'avx2', 'avx512bw', 'avx512' or 'auto' (the best); OMNICAM_SIMD sets the start value");
}

#include "lspbd/core/geometry.hpp"

#include "bindings.hpp"

namespace lspbd::python {

void bind_geometry(py::module_& m) {
  py::class_<Cylinder>(m, "Cylinder", "A capped cylinder (centre at mid-height).")
      .def(py::init([](Eigen::Vector3d c, Eigen::Vector3d axis, double r, double h) {
             return Cylinder{c, axis.normalized(), r, h};
           }),
           py::arg("center"), py::arg("axis"), py::arg("radius"), py::arg("height"))
      .def_readwrite("center", &Cylinder::center)
      .def_readwrite("axis", &Cylinder::axis)
      .def_readwrite("radius", &Cylinder::radius)
      .def_readwrite("height", &Cylinder::height);
  py::class_<Cuboid>(m, "Cuboid", "A box: centre, edge lengths along its axes, rotation (columns = its axes).")
      .def(py::init([](Eigen::Vector3d c, Eigen::Vector3d size, Eigen::Matrix3d rot) {
             return Cuboid{c, size, rot};
           }),
           py::arg("center"), py::arg("size"), py::arg("rotation") = Eigen::Matrix3d::Identity())
      .def_readwrite("center", &Cuboid::center)
      .def_readwrite("size", &Cuboid::size)
      .def_readwrite("rotation", &Cuboid::rotation);
  py::class_<Sphere>(m, "Sphere")
      .def(py::init([](Eigen::Vector3d c, double r) {
             return Sphere{c, r};
           }),
           py::arg("center"), py::arg("radius"))
      .def_readwrite("center", &Sphere::center)
      .def_readwrite("radius", &Sphere::radius);
  py::class_<Obstacle>(m, "Obstacle",
                       "A named shape; velocity: of its pose this cycle, task units/s (moving obstacles).")
      .def(py::init([](std::string name, std::variant<Cylinder, Cuboid, Sphere> shape, Eigen::Vector3d velocity) {
             return Obstacle{std::move(name), std::move(shape), velocity};
           }),
           py::arg("name"), py::arg("shape"), py::arg("velocity") = Eigen::Vector3d::Zero())
      .def_readwrite("name", &Obstacle::name)
      .def_readwrite("shape", &Obstacle::shape)
      .def_readwrite("velocity", &Obstacle::velocity);
  m.def("distance_gradient", py::overload_cast<const Obstacle&, const Eigen::Vector3d&>(&distance_gradient),
        py::arg("obstacle"), py::arg("p"), "Outward unit normal: the gradient of the signed distance.");
  m.def("distance_gamma", &distance_gamma, py::arg("obstacle"), py::arg("p"), py::arg("margin"),
        "Gamma of the obstacle inflated by margin: 1 on its surface, > 1 outside.");
  m.def("reference_point", &reference_point, py::arg("obstacle"));
  m.def("signed_distance", py::overload_cast<const Obstacle&, const Eigen::Vector3d&>(&signed_distance),
        py::arg("obstacle"), py::arg("p"), "Exact signed distance (< 0 inside).");
  m.def("signed_distance", py::overload_cast<const Cylinder&, const Eigen::Vector3d&>(&signed_distance),
        py::arg("shape"), py::arg("p"));
  m.def("signed_distance", py::overload_cast<const Cuboid&, const Eigen::Vector3d&>(&signed_distance), py::arg("shape"),
        py::arg("p"));
  m.def("signed_distance", py::overload_cast<const Sphere&, const Eigen::Vector3d&>(&signed_distance), py::arg("shape"),
        py::arg("p"));
  py::class_<Boundary>(m, "Boundary")
      .def(py::init([](Eigen::Vector3d lo, Eigen::Vector3d hi) {
             return Boundary{lo, hi};
           }),
           py::arg("min"), py::arg("max"))
      .def_readwrite("min", &Boundary::min)
      .def_readwrite("max", &Boundary::max)
      .def("contains", &Boundary::contains, py::arg("p"));
}

}  // namespace lspbd::python

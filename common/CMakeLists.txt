# Layer 1: the pure maths (Eigen and the standard library only).
vantage_add_library(core
  SOURCES
    core/geometry.cpp
    core/virtual_field.cpp
    core/importance.cpp
    core/coverage.cpp
    core/small_qp.cpp
    core/controller.cpp
    core/angle_aware.cpp
  DEPS Eigen3::Eigen)

# Layer 1: the pure maths (Eigen and the standard library only).
vantage_add_library(core
  SOURCES
    core/geometry.cpp
    core/safety_filter.cpp
    core/virtual_field.cpp
    core/importance.cpp
    core/coverage.cpp
    core/small_qp.cpp
    core/controller.cpp
    core/angle_aware.cpp
    core/exact_field.cpp
    core/angle_probe.cpp
    core/terrain.cpp
    core/visibility.cpp
    core/cao.cpp
    core/cao_world.cpp
    core/cao_flight.cpp
    core/camera.cpp
    core/scene.cpp
    core/render.cpp
    core/capture.cpp
    core/surface_score.cpp
    core/survey.cpp
    core/reconstructability.cpp
  DEPS Eigen3::Eigen)
# Vectorised reductions in the exact field's inner loop (#pragma omp simd), without OpenMP's
# runtime and without -ffast-math.
target_compile_options(vantage_core PRIVATE -fopenmp-simd)
# The sweep's square roots without errno's branch (nothing here reads errno), so that they
# pipeline; the results are the same IEEE square roots.
set_source_files_properties(core/visibility.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# Layer 2: scenario model, run records, the single-process reference run.
vantage_add_library(support
  SOURCES
    scenario.cpp
    scenario_schema.cpp
    run_record.cpp
    inprocess.cpp
    process.cpp
    wal.cpp
    file_io.cpp
    image_set.cpp
    camera_rig.cpp
    terrain_io.cpp
    cao_inprocess.cpp
  DEPS vantage::core yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog GDAL::GDAL ZLIB::ZLIB)
# The version, from project(VERSION) only (common/cli.hpp: --version on every executable).
target_compile_definitions(vantage_support PUBLIC VANTAGE_VERSION="${PROJECT_VERSION}")

# Layer 3: the middleware glue.
vantage_add_library(dds
  SOURCES
    dds/participant.cpp
    dds/convert.cpp
    dds/mission_link.cpp
    dds/impairment.cpp
    dds/rtps_guard.cpp
  DEPS vantage::core vantage::support vantage::msgs spdlog::spdlog)

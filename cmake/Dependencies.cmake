# Every find_package of the project, in one place.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Terrain files beyond .asc and .pgm (GeoTIFF and every raster GDAL reads).
find_package(GDAL 3 REQUIRED)
# The image set's PNG files (common/image_set.cpp): zlib's deflate and CRC-32.
find_package(ZLIB REQUIRED)
# vantage-reconstruct reads COLMAP's database (image ids).
find_package(SQLite3 REQUIRED)
if(VANTAGE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()
find_package(Threads REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

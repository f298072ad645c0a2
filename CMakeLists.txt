cmake_minimum_required(VERSION 3.22)
project(wheely VERSION 0.1.0 LANGUAGES C CXX)

# One library (libwheely) with a folder per pipeline stage; every program in cmd/ is a thin main over it.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)

option(WHEELY_TESTS "Build the unit tests" ON)
# AVX2/FMA (x86-64-v3, any x86 CPU since 2013) makes the float32 networks about 2.4 times faster than SSE2;
# "native" is faster still on this machine, "" builds for any x86-64.
set(WHEELY_MARCH "x86-64-v3" CACHE STRING "Target CPU for -march (x86-64-v3, native, or empty)")

# Each missing dependency stops the configure with the Debian package that provides it.
find_package(PkgConfig)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "pkg-config not found: install the Debian package 'pkg-config' (or run 'make deps')")
endif()
macro(wheely_require_pkg var module debpkg)
  pkg_check_modules(${var} QUIET IMPORTED_TARGET ${module})
  if(NOT ${var}_FOUND)
    message(FATAL_ERROR "${module} not found: install the Debian package '${debpkg}' (or run 'make deps')")
  endif()
endmacro()
wheely_require_pkg(ODE ode libode-dev)
wheely_require_pkg(URDFDOM urdfdom liburdfdom-dev)
# The XML library urdfdom itself parses with (a dependency of liburdfdom-dev): we parse first, for line numbers.
wheely_require_pkg(TINYXML tinyxml libtinyxml-dev)
# Deflate for the terrain previews' PNGs.
wheely_require_pkg(ZLIB zlib zlib1g-dev)
find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "Eigen3 not found: install the Debian package 'libeigen3-dev' (or run 'make deps')")
endif()
find_package(msgpack QUIET CONFIG)
if(NOT TARGET msgpackc-cxx)
  message(FATAL_ERROR "msgpack-c++ not found: install the Debian packages 'libmsgpack-cxx-dev libboost-dev' (or run 'make deps')")
endif()
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp)
if(NOT CLI11_INCLUDE_DIR)
  message(FATAL_ERROR "CLI11 not found: install the Debian package 'libcli11-dev' (or run 'make deps')")
endif()
find_path(BOOST_INCLUDE_DIR boost/predef.h)
if(NOT BOOST_INCLUDE_DIR)
  message(FATAL_ERROR "Boost headers not found (msgpack-c++ needs them): install the Debian package 'libboost-dev' (or run 'make deps')")
endif()
find_package(OpenMP QUIET)
if(NOT OpenMP_CXX_FOUND)
  message(FATAL_ERROR "OpenMP not found: install the Debian package 'libgomp1' (part of g++) or 'libomp-dev'")
endif()

set(WHEELY_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329), and false
  # -Wstringop-overflow, -Wstringop-overread and -Warray-bounds ones inside std::string's inlined copies once the
  # standard headers come from a precompiled header (where their lines no longer count as a system header's).
  set(WHEELY_PCH_QUIET -Wno-stringop-overflow -Wno-stringop-overread -Wno-array-bounds)
  list(APPEND WHEELY_WARNINGS -Wno-restrict ${WHEELY_PCH_QUIET})
endif()

# The programs find share/ data next to themselves once installed, or in the source tree when run from build/.
set(WHEELY_SHARE_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/wheely")

# A second physics engine for sim2sim evaluation (rollout/moe-run --engine mujoco) where Debian's libmujoco-dev is
# installed; without it the build is as before and --engine mujoco says so. ODE stays the default everywhere.
option(WHEELY_MUJOCO "Build the MuJoCo engine when libmujoco-dev is found" ON)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
set(WHEELY_HAVE_MUJOCO OFF)
if(WHEELY_MUJOCO AND MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  set(WHEELY_HAVE_MUJOCO ON)
  message(STATUS "engines: ODE and MuJoCo (${MUJOCO_LIBRARY})")
else()
  message(STATUS "engines: ODE only (MuJoCo not found or WHEELY_MUJOCO off: apt-get install libmujoco-dev)")
endif()

file(GLOB WHEELY_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/*/*.cpp)
list(FILTER WHEELY_LIB_SOURCES EXCLUDE REGEX "/lib/mpi/")
if(NOT WHEELY_HAVE_MUJOCO)
  list(FILTER WHEELY_LIB_SOURCES EXCLUDE REGEX "/lib/sim/mujoco_[a-z_]*\\.cpp$")
endif()
# The library's cold parts at -O1 (options, metrics' reports, pages and plots, exports; the programs' mains below
# too): they run once a command, and their compile is a good part of make test's time
# (docs/experiments/test-build-time.md). The physics, networks, training and streams keep the build's -O3. The cold
# parts are an object library of their own, so that each part's precompiled headers are made at its own -O.
file(GLOB WHEELY_COLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/app/*.cpp ${CMAKE_SOURCE_DIR}/lib/export/*.cpp
  ${CMAKE_SOURCE_DIR}/lib/metrics/*.cpp ${CMAKE_SOURCE_DIR}/lib/viz/*.cpp)
list(REMOVE_ITEM WHEELY_LIB_SOURCES ${WHEELY_COLD_SOURCES})
add_library(wheely_cold OBJECT ${WHEELY_COLD_SOURCES})
target_compile_options(wheely_cold PRIVATE -O1)
add_library(wheely STATIC ${WHEELY_LIB_SOURCES} $<TARGET_OBJECTS:wheely_cold>)
if(WHEELY_HAVE_MUJOCO)
  # Only the engine factory and the MuJoCo tests need to know: every other object is the same with or without it.
  set_source_files_properties(${CMAKE_SOURCE_DIR}/lib/sim/simulator.cpp
    ${CMAKE_SOURCE_DIR}/tests/unit/sim/mujoco_world_test.cpp PROPERTIES COMPILE_DEFINITIONS WHEELY_MUJOCO)
endif()
# Only the file that finds share/ needs the checkout's path and the version: other objects do not change with them.
set_source_files_properties(${CMAKE_SOURCE_DIR}/lib/app/cli.cpp PROPERTIES COMPILE_DEFINITIONS
  "WHEELY_VERSION=\"${PROJECT_VERSION}\";WHEELY_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";WHEELY_SHARE_RELATIVE=\"../${WHEELY_SHARE_INSTALL_DIR}\"")
# --version names the commit and the build: a header regenerated at every build (git describe), rewritten only
# when it changes, and included by cli.cpp alone.
string(TOUPPER "${CMAKE_BUILD_TYPE}" WHEELY_BUILD_TYPE_UPPER)
set(WHEELY_BUILD_FLAGS "${CMAKE_BUILD_TYPE}, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, \
${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${WHEELY_BUILD_TYPE_UPPER}} -march=${WHEELY_MARCH}")
string(REGEX REPLACE " +" " " WHEELY_BUILD_FLAGS "${WHEELY_BUILD_FLAGS}")
add_custom_target(wheely_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CMAKE_BINARY_DIR}/wheely_build_info.hpp
          "-DBUILD_FLAGS=${WHEELY_BUILD_FLAGS}" -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/wheely_build_info.hpp
  VERBATIM)
# Precompiled headers: parsing the standard library, msgpack, Eigen and ODE is about half of a file's compile
# (docs/experiments/test-build-time.md); they are parsed once a target instead of once a file. No output changes.
set(WHEELY_PCH_HEADERS <algorithm> <cmath> <filesystem> <fstream> <functional> <map> <memory> <sstream> <string>
  <vector> <Eigen/Core> <Eigen/Geometry> <msgpack.hpp> <ode/ode.h>)
foreach(part wheely wheely_cold)
  target_include_directories(${part} PUBLIC ${CMAKE_SOURCE_DIR}/lib ${CLI11_INCLUDE_DIR} ${BOOST_INCLUDE_DIR})
  target_link_libraries(${part} PUBLIC PkgConfig::ODE PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::ZLIB
    Eigen3::Eigen msgpackc-cxx OpenMP::OpenMP_CXX)
  target_compile_definitions(${part} PUBLIC MSGPACK_NO_BOOST)
  if(WHEELY_HAVE_MUJOCO)
    target_include_directories(${part} PUBLIC ${MUJOCO_INCLUDE_DIR})
    target_link_libraries(${part} PUBLIC ${MUJOCO_LIBRARY})
  endif()
  add_dependencies(${part} wheely_build_info)
  target_include_directories(${part} PRIVATE ${CMAKE_BINARY_DIR})
  target_compile_options(${part} PRIVATE ${WHEELY_WARNINGS})
  if(WHEELY_MARCH)
    target_compile_options(${part} PUBLIC -march=${WHEELY_MARCH})
    if(WHEELY_MARCH STREQUAL "native" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 warns falsely inside Eigen's AVX-512 kernels.
      target_compile_options(${part} PUBLIC -Wno-maybe-uninitialized)
    endif()
  endif()
  set_target_properties(${part} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_precompile_headers(${part} PRIVATE ${WHEELY_PCH_HEADERS})
endforeach()

file(GLOB WHEELY_PROGRAMS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cmd/*.cpp)
foreach(src ${WHEELY_PROGRAMS})
  get_filename_component(prog ${src} NAME_WE)
  add_executable(${prog} ${src})
  target_link_libraries(${prog} PRIVATE wheely)
  target_compile_options(${prog} PRIVATE ${WHEELY_WARNINGS} -O1)
  set_target_properties(${prog} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS ${prog} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# Data-parallel ppo-train over MPI when Open MPI is installed (mpirun -np N ppo-train ...); without it ppo-train
# is one process, as before. Only ppo-train links MPI.
option(WHEELY_MPI "Build ppo-train with MPI when it is found" ON)
if(WHEELY_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(WHEELY_MPI AND MPI_CXX_FOUND)
  message(STATUS "ppo-train: data-parallel over MPI ${MPI_CXX_VERSION}")
  add_library(wheely_mpi STATIC ${CMAKE_SOURCE_DIR}/lib/mpi/mpi_comm.cpp)
  target_link_libraries(wheely_mpi PUBLIC wheely MPI::MPI_CXX)
  target_compile_options(wheely_mpi PRIVATE ${WHEELY_WARNINGS})
  target_link_libraries(ppo-train PRIVATE wheely_mpi)
  target_compile_definitions(ppo-train PRIVATE WHEELY_MPI)
else()
  message(STATUS "ppo-train: one process (Open MPI not found: apt-get install libopenmpi-dev openmpi-bin)")
endif()

file(GLOB WHEELY_MAN_PAGES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/man/man1/*.1)
install(FILES ${WHEELY_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/share/ DESTINATION ${WHEELY_SHARE_INSTALL_DIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/robots DESTINATION ${WHEELY_SHARE_INSTALL_DIR})
# README, LICENSE and docs/ under share/doc/wheely, as a Debian package would put them.
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(WHEELY_TESTS)
  enable_testing()
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    message(FATAL_ERROR "GoogleTest not found: install the Debian package 'libgtest-dev' (or run 'make deps')")
  endif()
  file(GLOB WHEELY_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/unit/*/*_test.cpp)
  add_executable(wheely_unit_tests ${WHEELY_UNIT_TESTS})
  target_link_libraries(wheely_unit_tests PRIVATE wheely GTest::gtest GTest::gtest_main)
  # The test files at -O1 (the library they test keeps the build's -O3): their compile is most of make test's time,
  # and their own code is glue around the library's calls (docs/experiments/test-build-time.md).
  target_compile_options(wheely_unit_tests PRIVATE -O1 ${WHEELY_PCH_QUIET})
  target_precompile_headers(wheely_unit_tests PRIVATE ${WHEELY_PCH_HEADERS} <gtest/gtest.h>)
  target_compile_definitions(wheely_unit_tests PRIVATE WHEELY_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
    WHEELY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  include(GoogleTest)
  # ctest -j runs the tests side by side, one core each: a test's matrix products on one thread, so that tiny
  # products never wait for a second thread on a busy core (a test's own set_threads still applies).
  gtest_discover_tests(wheely_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
endif()

# The benchmark programs (bench/*/run.sh runs them; `make bench`): built with every build, so a change that breaks
# them fails the build and the tests, and linked through the library's target, so they get its flags and its
# dependencies (ODE, urdfdom, tinyxml, zlib, OpenMP). mujoco_bench only with the MuJoCo engine (WHEELY_MUJOCO).
option(WHEELY_BENCH "Build the benchmark programs (bench/)" ON)
if(WHEELY_BENCH)
  foreach(bench sim/ode_bench nn/update_bench nn/controller_bench nn/controller_pipe_bench)
    get_filename_component(name ${bench} NAME)
    add_executable(${name} ${CMAKE_SOURCE_DIR}/bench/${bench}.cpp)
    target_link_libraries(${name} PRIVATE wheely)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
  if(WHEELY_HAVE_MUJOCO)
    add_executable(mujoco_bench ${CMAKE_SOURCE_DIR}/bench/sim/mujoco_bench.cpp)
    target_link_libraries(mujoco_bench PRIVATE wheely)
    set_target_properties(mujoco_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  else()
    message(STATUS "bench: no mujoco_bench (MuJoCo not found: apt-get install libmujoco-dev)")
  endif()
endif()

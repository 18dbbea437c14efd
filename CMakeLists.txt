cmake_minimum_required(VERSION 3.25)
project(skelform VERSION 0.1.0 LANGUAGES CXX)

# Build with /usr/bin/python3 (Debian's own: 3.11 in Debian 12, whose Blender 3.4 uses it; 3.13 in
# Debian 13, whose Blender 4.3 uses it), never the pyenv python3 that may come first on PATH: the
# module's ABI must match Blender's Python.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SKELFORM_BUILD_PYTHON "Build the pybind11 module" ON)
# Tests only when this is the top-level project (not when added with add_subdirectory).
option(SKELFORM_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(SKELFORM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SKELFORM_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)

if(SKELFORM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # clang's UBSan flags a third-party idiom in oneTBB (tests/fuzz/ubsan_ignorelist.txt says which).
    add_compile_options(-fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/ubsan_ignorelist.txt)
  endif()
endif()
if(SKELFORM_FUZZ)
  # The core library (not just the harnesses) gets libFuzzer's coverage instrumentation and the
  # same sanitizers, otherwise the fuzzer is blind to the parser/engine code it should explore.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/ubsan_ignorelist.txt)
endif()

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings for every target this project builds (library, module, tests, harnesses).
add_compile_options(-Wall -Wextra)

# One algorithm per header/source pair, one folder per family (docs/architecture.md). Each
# family lists its sources so a new file is a deliberate edit, not a glob side effect.
set(SKELFORM_SRC ${CMAKE_CURRENT_SOURCE_DIR}/native/src)
set(SKELFORM_CORE_FAMILY_SOURCES
  ${SKELFORM_SRC}/core/mesh.cpp
  ${SKELFORM_SRC}/core/mesh_hash.cpp
  ${SKELFORM_SRC}/core/triangle_area.cpp)
set(SKELFORM_IO_SOURCES
  ${SKELFORM_SRC}/io/compact_number.cpp
  ${SKELFORM_SRC}/io/descriptor_io.cpp
  ${SKELFORM_SRC}/io/json_reader.cpp
  ${SKELFORM_SRC}/io/mesh_io.cpp
  ${SKELFORM_SRC}/io/range_coder.cpp)
set(SKELFORM_VOXEL_SOURCES
  ${SKELFORM_SRC}/voxel/thinning.cpp
  ${SKELFORM_SRC}/voxel/voxel_grid.cpp
  ${SKELFORM_SRC}/voxel/voxelize.cpp)
set(SKELFORM_SKELETON_SOURCES
  ${SKELFORM_SRC}/skeleton/reclassify_joint_clusters.cpp
  ${SKELFORM_SRC}/skeleton/remove_sub_branches.cpp
  ${SKELFORM_SRC}/skeleton/replace_close_joints.cpp
  ${SKELFORM_SRC}/skeleton/skeleton_graph.cpp
  ${SKELFORM_SRC}/skeleton/skeleton_graph_edit.cpp
  ${SKELFORM_SRC}/skeleton/skeleton_refine.cpp
  ${SKELFORM_SRC}/skeleton/smooth_skeleton.cpp
  ${SKELFORM_SRC}/skeleton/surface_radii.cpp)
set(SKELFORM_PARTS_SOURCES
  ${SKELFORM_SRC}/parts/cut_justification.cpp
  ${SKELFORM_SRC}/parts/decompose.cpp
  ${SKELFORM_SRC}/parts/detail/boundary_walk.cpp
  ${SKELFORM_SRC}/parts/detail/initial_parts.cpp
  ${SKELFORM_SRC}/parts/detail/part_merges.cpp
  ${SKELFORM_SRC}/parts/detail/part_result.cpp
  ${SKELFORM_SRC}/parts/detail/part_splits.cpp
  ${SKELFORM_SRC}/parts/detail/shortest_paths.cpp
  ${SKELFORM_SRC}/parts/detail/surface_cuts.cpp
  ${SKELFORM_SRC}/parts/plate_waist.cpp
  ${SKELFORM_SRC}/parts/profile_cuts.cpp
  ${SKELFORM_SRC}/parts/shell_merge.cpp
  ${SKELFORM_SRC}/parts/solid_waist.cpp
  ${SKELFORM_SRC}/parts/pipeline.cpp
  ${SKELFORM_SRC}/parts/shape_frame.cpp)
set(SKELFORM_THUMBNAIL_SOURCES
  ${SKELFORM_SRC}/thumbnail/dcylinder.cpp
  ${SKELFORM_SRC}/thumbnail/detail/budget_units.cpp
  ${SKELFORM_SRC}/thumbnail/detail/distortion.cpp
  ${SKELFORM_SRC}/thumbnail/detail/part_slices.cpp
  ${SKELFORM_SRC}/thumbnail/detail/ring_fit.cpp
  ${SKELFORM_SRC}/thumbnail/detail/rounded_ends.cpp
  ${SKELFORM_SRC}/thumbnail/detail/surface_sampler.cpp
  ${SKELFORM_SRC}/thumbnail/ellipse_measurements.cpp
  ${SKELFORM_SRC}/thumbnail/fit_thumbnail.cpp
  ${SKELFORM_SRC}/thumbnail/measure_parts.cpp
  ${SKELFORM_SRC}/thumbnail/merge_part_shapes.cpp
  ${SKELFORM_SRC}/thumbnail/shape_descriptor.cpp
  ${SKELFORM_SRC}/thumbnail/thumbnail.cpp
  ${SKELFORM_SRC}/thumbnail/thumbnail_binary.cpp)

add_library(skelform_core STATIC
  ${SKELFORM_CORE_FAMILY_SOURCES} ${SKELFORM_IO_SOURCES} ${SKELFORM_VOXEL_SOURCES}
  ${SKELFORM_SKELETON_SOURCES} ${SKELFORM_PARTS_SOURCES} ${SKELFORM_THUMBNAIL_SOURCES})
target_include_directories(skelform_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/native/include)
target_link_libraries(skelform_core PUBLIC Eigen3::Eigen PRIVATE OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
# Debian's OpenVDB needs Imath's half tables at link time (docs/architecture.md).
find_library(IMATH_LIB NAMES Imath-3_1 Imath)
if(IMATH_LIB)
  target_link_libraries(skelform_core PRIVATE ${IMATH_LIB})
endif()

# Pipeline B (dissertation ch. 5): the sketch family needs only Eigen and core/errors.h, so it
# is its own library and its tests build without OpenVDB.
# Refinement, mapping and the entry point:
set(SKELFORM_SKETCH_FRONT_SOURCES
  ${SKELFORM_SRC}/sketch/sketch_types.cpp
  ${SKELFORM_SRC}/sketch/detail/stroke_polygon.cpp
  ${SKELFORM_SRC}/sketch/refine_stroke.cpp
  ${SKELFORM_SRC}/sketch/curve_fit.cpp
  ${SKELFORM_SRC}/sketch/map_strokes.cpp
  ${SKELFORM_SRC}/sketch/part_tree.cpp
  ${SKELFORM_SRC}/sketch/mirror_element.cpp
  ${SKELFORM_SRC}/sketch/build_sketch.cpp)

# Element geometry and skinning:
set(SKELFORM_SKETCH_ELEMENT_SOURCES
  ${SKELFORM_SRC}/sketch/closed_tube.cpp
  ${SKELFORM_SRC}/sketch/complex_prism.cpp
  ${SKELFORM_SRC}/sketch/ellipsoid.cpp
  ${SKELFORM_SRC}/sketch/medial_axis_guide.cpp
  ${SKELFORM_SRC}/sketch/open_tube.cpp
  ${SKELFORM_SRC}/sketch/prism.cpp
  ${SKELFORM_SRC}/sketch/detail/extrude_region.cpp
  ${SKELFORM_SRC}/sketch/detail/polygon2d.cpp
  ${SKELFORM_SRC}/sketch/detail/ring_mesh.cpp
  ${SKELFORM_SRC}/sketch/detail/skeleton_correction.cpp
  ${SKELFORM_SRC}/sketch/detail/triangulate_polygon.cpp
  ${SKELFORM_SRC}/sketch/detail/tube_core.cpp
  ${SKELFORM_SRC}/sketch/detail/tube_cross_section.cpp
  ${SKELFORM_SRC}/sketch/detail/tube_skinning.cpp)

add_library(skelform_sketch STATIC ${SKELFORM_SKETCH_FRONT_SOURCES} ${SKELFORM_SKETCH_ELEMENT_SOURCES})
target_include_directories(skelform_sketch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/native/include)
target_link_libraries(skelform_sketch PUBLIC Eigen3::Eigen)

if(SKELFORM_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYTHON_EXECUTABLE ${Python_EXECUTABLE})
  # Any Python 3 from 3.11 (the module is built for whichever minor version this is; Blender
  # needs the one matching its own Python, docs/extension.md).
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.10 REQUIRED CONFIG)
  # module.cpp declares the module; one bind_<family>.cpp per family; bindings.cpp holds the
  # shared converters, progress bridge and exception translation.
  set(SKELFORM_PY ${CMAKE_CURRENT_SOURCE_DIR}/native/python)
  set(SKELFORM_PY_SOURCES
    ${SKELFORM_PY}/module.cpp
    ${SKELFORM_PY}/bindings.cpp
    ${SKELFORM_PY}/bind_core.cpp
    ${SKELFORM_PY}/bind_io.cpp
    ${SKELFORM_PY}/bind_voxel.cpp
    ${SKELFORM_PY}/bind_skeleton.cpp
    ${SKELFORM_PY}/bind_parts.cpp
    ${SKELFORM_PY}/bind_thumbnail.cpp
    ${SKELFORM_PY}/bind_sketch.cpp)
  pybind11_add_module(_native MODULE ${SKELFORM_PY_SOURCES})
  target_link_libraries(_native PRIVATE skelform_core skelform_sketch)

  # A second module for another CPython, from its headers alone (no interpreter of that version
  # needed): scripts/build_python_module.sh passes the headers and a pybind11 that supports that
  # Python, unpacked from Debian packages, so Debian 12's toolchain builds the CPython 3.13
  # module (Blender 5.1+, Debian 13's 4.3) with the same glibc floor as the 3.11 one. Only the
  # binding sources are compiled again; the static core libraries are shared.
  set(SKELFORM_EXTRA_PYTHON_INCLUDE "" CACHE PATH "Python.h folder of an extra CPython to build _native for")
  set(SKELFORM_EXTRA_PYTHON_SOABI "" CACHE STRING "its SOABI, e.g. cpython-313-x86_64-linux-gnu")
  set(SKELFORM_EXTRA_INCLUDE "" CACHE STRING "include folders searched first for it (pybind11, pyconfig.h)")
  if(SKELFORM_EXTRA_PYTHON_INCLUDE)
    if(NOT SKELFORM_EXTRA_PYTHON_SOABI)
      message(FATAL_ERROR "SKELFORM_EXTRA_PYTHON_SOABI must be set with SKELFORM_EXTRA_PYTHON_INCLUDE")
    endif()
    add_library(_native_extra MODULE ${SKELFORM_PY_SOURCES})
    target_include_directories(_native_extra BEFORE PRIVATE ${SKELFORM_EXTRA_INCLUDE} ${SKELFORM_EXTRA_PYTHON_INCLUDE})
    target_link_libraries(_native_extra PRIVATE skelform_core skelform_sketch)
    # What pybind11_add_module does for the host module: hidden symbols, no lib prefix, the
    # ABI-tagged suffix, and no libpython (the interpreter provides its symbols).
    set_target_properties(_native_extra PROPERTIES
      PREFIX "" OUTPUT_NAME "_native" SUFFIX ".${SKELFORM_EXTRA_PYTHON_SOABI}.so"
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python-${SKELFORM_EXTRA_PYTHON_SOABI}
      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    target_link_options(_native_extra PRIVATE -s)
  endif()
endif()

if(SKELFORM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per tests/cpp/**/test_*.cpp so each can be built and run on its own;
  # tests/cpp/sketch/ links only the sketch library.
  file(GLOB_RECURSE SKELFORM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  foreach(src ${SKELFORM_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp)
    if(src MATCHES "/tests/cpp/sketch/")
      target_link_libraries(${name} PRIVATE skelform_sketch GTest::gtest GTest::gtest_main)
    else()
      target_link_libraries(${name} PRIVATE skelform_core GTest::gtest GTest::gtest_main)
    endif()
    target_compile_definitions(${name} PRIVATE SKELFORM_SHARED_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endforeach()
endif()

if(SKELFORM_FUZZ)
  file(GLOB SKELFORM_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(src ${SKELFORM_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE skelform_core)
  endforeach()
endif()

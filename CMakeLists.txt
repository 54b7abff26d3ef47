cmake_minimum_required(VERSION 3.20)
project(parting VERSION 0.1.0 LANGUAGES C CXX)

# Layers are targets (see README "Architecture"): core -> render -> ui -> app.
# Every dependency comes from Debian 12's packages; nothing is downloaded.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PARTING_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(PARTING_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARTING_BUILD_EDITOR "Build render/, ui/ and the editor (needs GL, GLFW, ImGui, OSMesa)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(PARTING_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)   # the 16-bit height-map PNG encoder (core/png16)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MAXFLOW REQUIRED IMPORTED_TARGET maxflow)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
# print.3mf (core/three_mf). Not through lib3MF.pc: it asks for -lzip, whose
# link symlink only libzip-dev ships, while lib3MF.so already links libzip.
find_library(LIB3MF_LIBRARY 3MF REQUIRED)
find_path(LIB3MF_INCLUDE_DIR Model/COM/NMR_DLLInterfaces.h PATH_SUFFIXES lib3mf REQUIRED)

add_subdirectory(core)
add_subdirectory(bench)
if(PARTING_BUILD_EDITOR)
  add_subdirectory(render)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(PARTING_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# core: the algorithm library. No OpenGL, no ImGui, no GLFW.
file(GLOB PARTING_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(parting_core STATIC ${PARTING_CORE_SOURCES})
target_include_directories(parting_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(parting_core PRIVATE -Wall -Wextra)
target_link_libraries(parting_core
  PUBLIC Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL OpenMeshCore TinyGLTF::TinyGLTF PkgConfig::MAXFLOW PkgConfig::POLYCLIPPING TBB::tbb ZLIB::ZLIB ${LIB3MF_LIBRARY})
# lib3mf's headers define Windows-style names (DWORD, BOOL, _In_, ...): only
# the one file that talks to it sees them.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/three_mf.cpp PROPERTIES INCLUDE_DIRECTORIES "${LIB3MF_INCLUDE_DIR}")



# Reference implementations and helpers for `parting bench` (issue: paper-scale
# speed). Kept out of parting_core: they exist only to be measured against.
file(GLOB PARTING_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(parting_bench STATIC ${PARTING_BENCH_SOURCES})
target_include_directories(parting_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(parting_bench PRIVATE -Wall -Wextra)
target_link_libraries(parting_bench PUBLIC parting_core PRIVATE CGAL::CGAL PkgConfig::MAXFLOW TBB::tbb)

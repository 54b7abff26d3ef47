file(GLOB PARTING_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(parting ${PARTING_APP_SOURCES})
target_compile_options(parting PRIVATE -Wall -Wextra)
target_link_libraries(parting PRIVATE parting_core)

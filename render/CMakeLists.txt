# render: OpenGL 3.3 core drawing of a Scene with a Camera into the currently
# bound framebuffer. No GLFW, no ImGui: GL entry points come from a table the
# context provider fills (render/gl_api.h), so the same code runs in a GLFW
# window and in an OSMesa context.
set(PARTING_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
file(GLOB PARTING_SHADER_FILES CONFIGURE_DEPENDS ${PARTING_SHADER_DIR}/*.glsl)
set(PARTING_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.cpp)
add_custom_command(
  OUTPUT ${PARTING_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PARTING_SHADER_DIR} -DOUTPUT=${PARTING_SHADER_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${PARTING_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/*.glsl"
  VERBATIM)

file(GLOB PARTING_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(parting_render STATIC ${PARTING_RENDER_SOURCES} ${PARTING_SHADER_CPP})
target_compile_options(parting_render PRIVATE -Wall -Wextra)
target_link_libraries(parting_render PUBLIC parting_core PRIVATE TBB::tbb)

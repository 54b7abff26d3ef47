# ui: ImGui widgets over the EditorState struct, the brush, undo and the
# snapshot types. No backends, no GLFW, no threads: those live in app/.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

file(GLOB PARTING_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(parting_ui STATIC ${PARTING_UI_SOURCES})
target_compile_options(parting_ui PRIVATE -Wall -Wextra)
target_link_libraries(parting_ui PUBLIC parting_render PkgConfig::IMGUI)

# ui: ImGui widgets over the EditorState struct (no backends, no GLFW), plus
# the editor's app-layer library (GLFW window, OSMesa, ImGui backends, the
# worker thread) built from the app/ files the editor engineer owns.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(glfw3 REQUIRED)

file(GLOB PARTING_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(parting_ui STATIC ${PARTING_UI_SOURCES})
target_compile_options(parting_ui PRIVATE -Wall -Wextra)
target_link_libraries(parting_ui PUBLIC parting_render PkgConfig::IMGUI)

set(app ${PROJECT_SOURCE_DIR}/app)
file(GLOB PARTING_EDITOR_SOURCES CONFIGURE_DEPENDS
  ${app}/editor*.cpp ${app}/gl_context*.cpp ${app}/screenshot*.cpp ${app}/worker*.cpp ${app}/session*.cpp
  ${app}/imgui_*.cpp)
add_library(parting_editor STATIC ${PARTING_EDITOR_SOURCES})
target_compile_options(parting_editor PRIVATE -Wall -Wextra)
target_link_libraries(parting_editor PUBLIC parting_ui glfw PkgConfig::OSMESA PkgConfig::STB TBB::tbb)

# app/CMakeLists.txt (the lead's) globs app/*.cpp into `parting`, so the
# executable compiles the editor's app files too and needs their libraries;
# tests/test_render*, test_editor* need them as well. Both targets are created
# after this directory, hence the deferred call at the end of the top level.
function(parting_link_editor_targets)
  if(TARGET parting)
    target_link_libraries(parting PRIVATE parting_editor)
  endif()
  get_property(test_targets DIRECTORY ${PROJECT_SOURCE_DIR}/tests PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${test_targets})
    if(t MATCHES "^test_(render|editor|screenshot)")
      target_link_libraries(${t} PRIVATE parting_editor)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL parting_link_editor_targets)

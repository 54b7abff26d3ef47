# app: the `parting` executable. The command-line commands (main.cpp, cli_*.cpp)
# are compiled into the executable; the editor's files (GLFW window, OSMesa,
# the ImGui draw path, the worker thread, sessions, screenshots) form the
# library parting_editor, which the executable and the editor tests link.
# Each file is compiled once: the editor files are removed from the executable's list.
find_package(CLI11 CONFIG REQUIRED)

set(app ${CMAKE_CURRENT_SOURCE_DIR})
file(GLOB PARTING_APP_SOURCES CONFIGURE_DEPENDS ${app}/*.cpp)
file(GLOB PARTING_EDITOR_SOURCES CONFIGURE_DEPENDS
  ${app}/editor*.cpp ${app}/gl_context*.cpp ${app}/screenshot*.cpp ${app}/worker*.cpp ${app}/session_io*.cpp)
if(PARTING_EDITOR_SOURCES)
  list(REMOVE_ITEM PARTING_APP_SOURCES ${PARTING_EDITOR_SOURCES})
endif()

add_executable(parting ${PARTING_APP_SOURCES})
target_compile_options(parting PRIVATE -Wall -Wextra)
target_link_libraries(parting PRIVATE parting_core parting_bench CLI11::CLI11)

if(PARTING_BUILD_EDITOR)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  find_package(glfw3 REQUIRED)
  add_library(parting_editor STATIC ${PARTING_EDITOR_SOURCES})
  target_compile_options(parting_editor PRIVATE -Wall -Wextra)
  target_link_libraries(parting_editor PUBLIC parting_ui glfw PkgConfig::OSMESA PkgConfig::STB TBB::tbb)
  target_link_libraries(parting PRIVATE parting_editor)
  # main.cpp registers `edit` and `screenshot` only when the editor is built.
  target_compile_definitions(parting PRIVATE PARTING_WITH_EDITOR=1)

  # The tests of the editor (tests/test_render*, test_editor*, tests/slow/test_editor*)
  # link parting_editor. tests/ is added after this directory, hence the deferred call.
  function(parting_link_editor_tests)
    get_property(test_targets DIRECTORY ${PROJECT_SOURCE_DIR}/tests PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t ${test_targets})
      if(t MATCHES "^test_(render|editor|screenshot)")
        target_link_libraries(${t} PRIVATE parting_editor)
      endif()
    endforeach()
  endfunction()
  if(PARTING_BUILD_TESTS)
    cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL parting_link_editor_tests)
  endif()
endif()

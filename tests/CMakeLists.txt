# GoogleTest suite. Every tests/test_*.cpp is its own executable (parallel
# builds, small relinks); tests/slow/*.cpp get the ctest label "slow" and are
# left out of the default run (`ctest -LE slow`).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(parting_test_support STATIC support.cpp)
target_link_libraries(parting_test_support PUBLIC parting_core parting_bench GTest::gtest)
target_compile_definitions(parting_test_support PUBLIC
  PARTING_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PARTING_BINARY_DIR="${PROJECT_BINARY_DIR}"
  PARTING_EXECUTABLE="$<TARGET_FILE:parting>"
  $<$<BOOL:${PARTING_SANITIZE}>:PARTING_SANITIZED>)

function(parting_add_test_dir pattern label)
  file(GLOB test_sources CONFIGURE_DEPENDS ${pattern})
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    # The editor's tests need render/, ui/ and the editor library.
    if(NOT PARTING_BUILD_EDITOR AND name MATCHES "^test_(render|editor|screenshot)")
      continue()
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE parting_test_support GTest::gtest_main)
    add_dependencies(${name} parting)
    # Under the sanitizers, Mesa (OSMesa, the GLX/DRI drivers it dlopens) leaks
    # a few hundred bytes per context at exit, reported from modules that are
    # already unloaded and so cannot be suppressed by name: leak checking is off
    # for the GL tests only; address and undefined-behaviour checks stay on.
    set(env "")
    if(PARTING_SANITIZE AND name MATCHES "^test_(render|editor|screenshot)")
      set(env "ASAN_OPTIONS=detect_leaks=0")
    elseif(PARTING_SANITIZE)
      # lib3mf's libzip leaks a little on every read (tests/lsan.supp); the
      # parting processes the tests start inherit this.
      set(env "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
    endif()
    if(label)
      gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                           PROPERTIES LABELS ${label} TIMEOUT 1800 ENVIRONMENT "${env}")
    else()
      gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "${env}")
    endif()
  endforeach()
endfunction()

parting_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp "")
parting_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/slow/*.cpp slow)

# test_mill decodes the 16-bit height maps with stb_image (an independent PNG reader).
if(TARGET test_mill)
  pkg_check_modules(STB_TESTS REQUIRED IMPORTED_TARGET stb)
  target_link_libraries(test_mill PRIVATE PkgConfig::STB_TESTS)
endif()

find_package(doctest REQUIRED)

# One doctest main shared by all test programs.
add_library(crackle_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(crackle_doctest_main PUBLIC doctest::doctest crackle::crackle)

# Each tests/test_*.cpp is its own program, so a failing law test names itself in ctest.
file(GLOB CRACKLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS CRACKLE_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE crackle_doctest_main crackle::crackle crackle_warnings doctest::doctest)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CRACKLE_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out")
endforeach()

# Concept archetypes: compile-time checks only.
file(GLOB CRACKLE_STATIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/static/*.cpp)
if(CRACKLE_STATIC_SOURCES)
  add_library(crackle_static_checks OBJECT ${CRACKLE_STATIC_SOURCES})
  target_link_libraries(crackle_static_checks PRIVATE crackle::crackle crackle_warnings)
endif()

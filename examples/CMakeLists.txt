# One program per example, all in ${CMAKE_BINARY_DIR}/examples/.
find_package(CLI11 REQUIRED)

function(crackle_add_example name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE crackle::crackle CLI11::CLI11 crackle_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
endfunction()

crackle_add_example(lattice_compression)
crackle_add_example(custom_bond_law)
crackle_add_example(calibrate)

# Specimens: radius-expansion packing + bonding, and fibre RVEs (paper 3.1, 4.1).
crackle_add_example(make_specimen)
crackle_add_example(make_rve)
crackle_add_example(criteria)  # Hashin and Puck envelopes as CSV (paper 5.1)
if(TARGET crackle_sweep)  # the failure envelope as a sweep over its own cases (paper 5.1, Fig 18)
  crackle_add_example(biaxial_envelope)
  target_link_libraries(biaxial_envelope PRIVATE crackle::sweep)
  crackle_add_example(rve_study)  # transverse elasticity against RVE size (paper 4.1, Fig 9)
  target_link_libraries(rve_study PRIVATE crackle::sweep)
endif()

# RVEs to final failure: transverse compression and shear (paper 4.2-4.3).
crackle_add_example(transverse_compression)
crackle_add_example(transverse_shear)

# Each example run as a user would, with bad input and with a small good run (tests/cases.cmake).
if(CRACKLE_BUILD_TESTS)
  enable_testing()
  include(tests/cases.cmake)
endif()

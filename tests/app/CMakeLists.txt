# Seat ECU application tests (GoogleTest, fake HAL).
add_executable(test_app test_diff.cpp test_state_machine.cpp test_ecu.cpp)
target_link_libraries(test_app PRIVATE seat_ecu_app GTest::gtest_main)
gtest_discover_tests(test_app TEST_PREFIX "" DISCOVERY_TIMEOUT 60)

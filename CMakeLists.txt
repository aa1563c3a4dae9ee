# Seat-suspension ECU, vibratory-roller plant and SIL — top-level build.
# Presets (CMakePresets.json): dev, release, asan (host) and cortex-m4 (cross, firmware only).
cmake_minimum_required(VERSION 3.25)
project(seat_ecu VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEAT_BUILD_TESTS "Build the GoogleTest suites and register them with ctest" ON)
option(SEAT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

# Every executable lands in build/<preset>/bin (README documents these paths).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings are errors everywhere; the firmware adds -Wconversion & co. (firmware/CMakeLists.txt).
add_compile_options(-Wall -Wextra -Werror)

if(SEAT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The project's Python (tools/bootstrap makes it); generators and test oracles run with it.
set(SEAT_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Project virtualenv python")

if(SEAT_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(firmware)
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(plant_sim)
  if(SEAT_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
endif()

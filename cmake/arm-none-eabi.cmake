# CMake toolchain file: bare-metal Cortex-M4 with Debian's arm-none-eabi-gcc 12 (+ newlib-nano).
# Used by the `cortex-m4` preset (CMakePresets.json); builds the MCU image (firmware/port/stm32f405)
# and the emulator images (firmware/port/mps2_an386) with the same flags.
#
# - Thumb-2, soft-float ABI: the control path is fixed point, so the FPU stays off and exception entry
#   never stacks FP context (keeps the worst-case stack small and predictable).
# - -ffunction-sections/-fdata-sections + --gc-sections: only what is called ends up in the image.
# - -fstack-usage (.su): tools/stack_report computes the worst-case stack with the call graph of the image.
# - --specs=nano.specs: newlib-nano for the few libc helpers (memcpy/memset) the compiler may emit.
# - No newlib start-up code (-nostartfiles): every port owns its vector table and Reset_Handler.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(_tc arm-none-eabi-)
find_program(SEAT_ARM_GCC ${_tc}gcc REQUIRED)
get_filename_component(_tcdir ${SEAT_ARM_GCC} DIRECTORY)
set(CMAKE_C_COMPILER   ${_tcdir}/${_tc}gcc)
set(CMAKE_CXX_COMPILER ${_tcdir}/${_tc}g++)
set(CMAKE_ASM_COMPILER ${_tcdir}/${_tc}gcc)
set(CMAKE_OBJCOPY      ${_tcdir}/${_tc}objcopy CACHE FILEPATH "objcopy for the firmware images")
set(CMAKE_SIZE         ${_tcdir}/${_tc}size    CACHE FILEPATH "size for the firmware images")

# Compiler checks must not try to link a hosted program.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(SEAT_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft")
set(CMAKE_C_FLAGS_INIT   "${SEAT_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fstack-usage -fno-common")
set(CMAKE_CXX_FLAGS_INIT "${SEAT_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fstack-usage -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${SEAT_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SEAT_ARM_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections -Wl,--print-memory-usage")

# Keep host headers/libraries out of the search.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(CMAKE_EXECUTABLE_SUFFIX_C   .elf)
set(CMAKE_EXECUTABLE_SUFFIX_CXX .elf)

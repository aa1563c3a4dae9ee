# Short libFuzzer runs (≈ 15 s per target) of tests/fuzz/fuzz_*.c. tools/fuzz builds them with clang
# (-fsanitize=fuzzer,address,undefined) into build/<preset>/fuzz. Registered in the ASan preset only (the
# fuzz binaries carry their own ASan + UBSan, so running them again under dev would only double the time).
# Long runs by hand: tools/fuzz {protocol|ecu} SECONDS [-runs=N].
if(SEAT_SANITIZE)
  foreach(target protocol ecu)
    add_test(NAME Fuzz.${target} COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz ${target} 15)
    set_tests_properties(Fuzz.${target} PROPERTIES
                         ENVIRONMENT "SEAT_FUZZ_DIR=${CMAKE_BINARY_DIR}/fuzz"
                         LABELS fuzz TIMEOUT 180)
  endforeach()
endif()

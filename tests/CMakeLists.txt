# GoogleTest suites, one folder per module (tests/<module>/); Python tests (pytest) live beside them.
foreach(sub fuzzy protocol app fuzz plant target sil experiment)
  add_subdirectory(${sub})
endforeach()

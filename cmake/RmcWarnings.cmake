# Our own targets build with warnings as errors; third-party headers come in as SYSTEM includes through their
# imported targets, so their warnings do not stop us.
add_library(rmc_warnings INTERFACE)
target_compile_options(rmc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                              -Wold-style-cast -Wcast-align -Werror)
# -Wnull-dereference is left out: GCC 12 reports false positives on std::vector at -O2 and above.

add_library(rmc_sanitizers INTERFACE)
if(RMC_SANITIZE)
  # -O1 after the build type's -O3: the optimisation AddressSanitizer recommends, and it compiles our Eigen, Ceres
  # and CLI11 code in half to a third of the time (docs/performance.md, "CI and test time"). NDEBUG stays as the
  # build type sets it, so the sanitizer pass checks the same code paths as the Release pass.
  target_compile_options(rmc_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=all -O1)
  target_link_options(rmc_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# Every rmc target links this: warnings, and sanitizers when asked for.
add_library(rmc_build_flags INTERFACE)
target_link_libraries(rmc_build_flags INTERFACE rmc_warnings rmc_sanitizers)

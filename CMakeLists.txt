cmake_minimum_required(VERSION 3.25)
project(furnace VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FURNACE_WERROR "Treat warnings as errors" OFF)
option(FURNACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(FURNACE_WERROR)
  add_compile_options(-Werror)
endif()
if(FURNACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Strict IEEE arithmetic: no -ffast-math, no contraction into FMA, so results do not depend on
# the optimiser and the machine (determinism).
add_compile_options($<$<COMPILE_LANGUAGE:C>:-ffp-contract=off>)

find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)

enable_testing()
add_subdirectory(engine)
add_subdirectory(harness)
add_subdirectory(tests)

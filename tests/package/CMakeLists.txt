# A consumer of the installed package (tests/CMakeLists.txt, ctest `package_consumer`):
# find_package(liquefy) from the prefix it was installed into, link the umbrella target.
cmake_minimum_required(VERSION 3.25)
project(liquefy_consumer LANGUAGES CXX)
find_package(liquefy 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE liquefy::liquefy)

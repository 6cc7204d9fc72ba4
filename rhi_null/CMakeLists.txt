# hm_rhi_null: the null backend. It implements the whole contract without a GPU: objects are
# created and counted, commands are recorded (and checked by the validation layer above it),
# nothing is drawn. The contract's non-image tests run on it (tests/CMakeLists.txt), and it is
# the smallest complete backend a porter can read.
add_library(hm_rhi_null STATIC src/null_device.cpp)
target_include_directories(hm_rhi_null PUBLIC include)
target_link_libraries(hm_rhi_null PUBLIC hm_rhi)

# The WebGPU backend's test devices (tests/CMakeLists.txt includes this file).
# webgpu: Dawn's Vulkan backend on SwiftShader (Dawn refuses lavapipe, "shaderUniform*Array-
# DynamicIndexing required", which stays the parity device), with a writable XDG_RUNTIME_DIR,
# which Dawn's Vulkan loader wants. HM_TEST_WEBGPU_ADAPTER picks another of Dawn's adapters (the
# GPU machine: NVIDIA).
set(hm_dawn_env "VK_ICD_FILENAMES=${HM_SWIFTSHADER_ICD}:${HM_LAVAPIPE_ICD};XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/test-output/xdg-runtime")
hm_test_device(webgpu BACKEND WebGPU ADAPTER SwiftShader ADAPTER_ENV HM_TEST_WEBGPU_ADAPTER FAMILY dawn ENV ${hm_dawn_env})
# webgpu-null: Dawn's Null backend, the contract's non-image cases.
hm_test_device(webgpu-null BACKEND WebGPU ADAPTER Null FAMILY dawn-null CONTRACT_ONLY ENV ${hm_dawn_env})

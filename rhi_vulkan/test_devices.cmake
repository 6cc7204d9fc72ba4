# The Vulkan backend's test devices (tests/CMakeLists.txt includes this file; docs/testing.md).
# vulkan: lavapipe, the parity and reference device.
hm_test_device(vulkan BACKEND Vulkan)
# vulkan-swiftshader: Google's SwiftShader Vulkan driver (Debian's chromium-common, installed by
# scripts/setup.sh), an implementation that shares no code with Mesa; its tests compare with
# lavapipe under the Filament image rule (tests/support/harness.h). Its processes see both ICDs.
hm_test_device(vulkan-swiftshader BACKEND Vulkan ADAPTER SwiftShader FAMILY swiftshader REQUIRES ${HM_SWIFTSHADER_ICD}
               ENV "VK_ICD_FILENAMES=${HM_SWIFTSHADER_ICD}:${HM_LAVAPIPE_ICD}")

# The GL backend's test devices (tests/CMakeLists.txt includes this file): llvmpipe through OSMesa
# (also the word "gl") and through EGL.
hm_test_device(gl-osmesa BACKEND GL GL_CONTEXT Osmesa ALIAS gl)
hm_test_device(gl-egl BACKEND GL GL_CONTEXT Egl)

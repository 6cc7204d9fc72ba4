# The null backend's test device: it draws nothing, so it runs only the cases tagged [contract].
hm_test_device(null BACKEND Null FAMILY null CONTRACT_ONLY)

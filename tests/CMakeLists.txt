# Unit tests beside each core, then service tests with real processes.
add_subdirectory(trim)
add_subdirectory(aero)
add_subdirectory(client)
add_subdirectory(convert)
add_subdirectory(worker)
add_subdirectory(store)
add_subdirectory(rpc)
add_subdirectory(integration)

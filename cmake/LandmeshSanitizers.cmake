# landmesh_sanitize(target): applies LANDMESH_SANITIZE to a target.
#   address -> AddressSanitizer + UndefinedBehaviorSanitizer
#   thread  -> ThreadSanitizer
function(landmesh_sanitize target)
  if(LANDMESH_SANITIZE STREQUAL "address")
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  elseif(LANDMESH_SANITIZE STREQUAL "thread")
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  elseif(NOT LANDMESH_SANITIZE STREQUAL "")
    message(FATAL_ERROR "LANDMESH_SANITIZE must be '', 'address' or 'thread'")
  endif()
endfunction()

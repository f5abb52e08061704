# landmesh_sanitize(target): applies LANDMESH_SANITIZE to a target.
#   address -> AddressSanitizer + UndefinedBehaviorSanitizer
#   thread  -> ThreadSanitizer
#
# With address: translation units of `target` that include oneTBB's flow
# graph (found by scanning the sources at configure time; today only
# src/pipeline/run_landmesh.cpp) are built without UBSan's vptr check.
# oneTBB 2021.8 (Debian 12) graph_task::destruct_and_deallocate<Derived>()
# runs the destructor and then static_casts `this` to Derived for the
# allocator, which the vptr check reports on every task ("downcast of
# address ... which does not point to an object of type
# 'input_node_task_bypass'", _flow_graph_impl.h:368; fixed upstream by
# oneTBB PR #667). The report cannot be suppressed at run time (the object's
# vptr is already gone, so there is no type name to match), and the check
# is emitted in our translation unit because the template is instantiated
# there. Every other UBSan check stays on in those files.
function(landmesh_sanitize target)
  if(LANDMESH_SANITIZE STREQUAL "address")
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    get_target_property(sources ${target} SOURCES)
    get_target_property(source_dir ${target} SOURCE_DIR)
    foreach(source IN LISTS sources)
      if(NOT IS_ABSOLUTE "${source}")
        set(source "${source_dir}/${source}")
      endif()
      if(source MATCHES "\\.cpp$" AND EXISTS "${source}")
        file(STRINGS "${source}" flow_graph_includes REGEX "^#include [<\"](oneapi/)?tbb/flow_graph\\.h[>\"]")
        if(flow_graph_includes)
          set_property(SOURCE "${source}" TARGET_DIRECTORY ${target} APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=vptr)
        endif()
      endif()
    endforeach()
  elseif(LANDMESH_SANITIZE STREQUAL "thread")
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  elseif(NOT LANDMESH_SANITIZE STREQUAL "")
    message(FATAL_ERROR "LANDMESH_SANITIZE must be '', 'address' or 'thread'")
  endif()
endfunction()

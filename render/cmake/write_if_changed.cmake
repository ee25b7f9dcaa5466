# hanim_write_if_changed(path text): writes `text` to `path` unless it holds it already, so that
# what depends on a generated file does not rebuild needlessly (embed_shaders, es_shader).
function(hanim_write_if_changed path text)
  if(EXISTS ${path})
    file(READ ${path} old)
    if(old STREQUAL text)
      return()
    endif()
  endif()
  file(WRITE ${path} "${text}")
endfunction()

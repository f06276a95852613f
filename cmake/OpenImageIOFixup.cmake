# Debian 12's OpenImageIO config lists /usr/include/opencv4, which only exists when
# OpenCV is installed; CMake refuses a missing include directory, so drop it. Used by
# lightwarp's own build and by the installed package's config (consumers hit it too).
foreach(oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${oiio_target})
    get_target_property(oiio_includes ${oiio_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(oiio_includes)
      list(FILTER oiio_includes EXCLUDE REGEX "opencv")
      set_target_properties(${oiio_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${oiio_includes}")
    endif()
  endif()
endforeach()

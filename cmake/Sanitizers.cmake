# MATCHLOC_SANITIZE=address,undefined instruments every target (used by .ci/run).
if(MATCHLOC_SANITIZE)
  add_compile_options(-fsanitize=${MATCHLOC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${MATCHLOC_SANITIZE})
endif()

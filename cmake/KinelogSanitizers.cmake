# AddressSanitizer + UndefinedBehaviorSanitizer for host and simulator code.
if(KINELOG_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

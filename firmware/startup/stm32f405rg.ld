/* Linker script for the STM32F405RG on the KL-1 board.
 *
 * Memory map from RM0090 §2.3 (Table 1) and the STM32F405xx datasheet (RG: 1 MiB flash):
 *   flash 1 MiB at 0x0800_0000, SRAM1+SRAM2 128 KiB at 0x2000_0000 (DMA-capable),
 *   CCM data RAM 64 KiB at 0x1000_0000 (CPU data bus only: no DMA, no code).
 *
 * SRAM, from the bottom: .data, .bss, .noinit (kept across resets: the fault record),
 * the heap (zero-sized unless an image asks for one with --defsym=__heap_size=N), and the
 * main stack at the top (--defsym=__stack_size=N, default 8 KiB). Listing the stack and
 * heap as sections makes them count in --print-memory-usage and arm-none-eabi-size, so
 * the budget test sees the RAM an image really reserves.
 *
 * CCM holds .ccmdata (initialised, copied from flash by the reset handler) and .ccmbss
 * (zeroed). Only buffers the CPU alone touches may go there (KINELOG_CCM_* in
 * kinelog/startup/sections.hpp). QEMU's netduinoplus2 maps no CCM, so images that run in
 * QEMU keep both sections empty; the reset handler then never touches CCM.
 */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
    CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

__stack_size = DEFINED(__stack_size) ? __stack_size : 8K;
__heap_size = DEFINED(__heap_size) ? __heap_size : 0;

SECTIONS
{
    /* The vector table must sit at the start of flash: the core fetches the initial SP
     * and the reset vector from 0x0800_0000 (aliased at 0 when booting from flash,
     * RM0090 §2.4). */
    .isr_vector :
    {
        . = ALIGN(4);
        KEEP(*(.isr_vector))
        . = ALIGN(4);
    } > FLASH

    .text :
    {
        . = ALIGN(4);
        *(.text .text.*)
        *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .preinit_array :
    {
        . = ALIGN(4);
        __preinit_array_start = .;
        KEEP(*(.preinit_array*))
        __preinit_array_end = .;
    } > FLASH
    .init_array :
    {
        . = ALIGN(4);
        __init_array_start = .;
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array*))
        __init_array_end = .;
    } > FLASH
    /* Destructors of statics never run (the firmware does not return from main); the
     * section is kept only so that libraries referring to it link. */
    .fini_array :
    {
        . = ALIGN(4);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array*))
    } > FLASH

    .data :
    {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > SRAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > SRAM

    /* Not zeroed at reset: survives a watchdog or fault reset (not a power cycle). */
    .noinit (NOLOAD) :
    {
        . = ALIGN(8);
        *(.noinit .noinit.*)
        . = ALIGN(8);
    } > SRAM

    .heap (NOLOAD) :
    {
        . = ALIGN(8);
        __heap_start = .;
        end = .;          /* newlib's _sbrk (self-test image only) grows from here */
        . = . + __heap_size;
        __heap_end = .;
    } > SRAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_limit = .;
        . = . + __stack_size;
        . = ALIGN(8);
        __stack_top = .;
    } > SRAM

    .ccmdata :
    {
        . = ALIGN(4);
        __ccmdata_start = .;
        *(.ccmdata .ccmdata.*)
        . = ALIGN(4);
        __ccmdata_end = .;
    } > CCM AT > FLASH
    __ccmdata_load = LOADADDR(.ccmdata);

    .ccmbss (NOLOAD) :
    {
        . = ALIGN(4);
        __ccmbss_start = .;
        *(.ccmbss .ccmbss.*)
        . = ALIGN(4);
        __ccmbss_end = .;
    } > CCM

    /* The stack must end inside SRAM (the linker has checked the regions already). */
    ASSERT(__stack_top <= ORIGIN(SRAM) + LENGTH(SRAM), "stack does not fit in SRAM")

    /DISCARD/ : { *(.ARM.attributes.discard) }
}

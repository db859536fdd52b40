// Placement of objects in the KL-1 memory map (see stm32f405rg.ld).
#pragma once

/// Zero-initialised object in the 64 KiB CCM RAM: CPU-only data (no DMA can reach CCM,
/// RM0090 §2.3.1). Images that run in QEMU must not use it (QEMU maps no CCM).
#define KINELOG_CCM_BSS __attribute__((section(".ccmbss")))
/// Initialised object in CCM RAM (copied from flash by the reset handler).
#define KINELOG_CCM_DATA __attribute__((section(".ccmdata")))
/// Object the reset handler leaves alone, so it survives a watchdog or fault reset.
#define KINELOG_NOINIT __attribute__((section(".noinit")))

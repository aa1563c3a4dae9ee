/* Linker script of the STM32F405RG seat ECU image (1 MiB flash at 0x08000000, 128 KiB SRAM at
   0x20000000; the 64 KiB CCM RAM is not used).
   Project budgets (issue 7): flash <= 32 KiB, RAM <= 8 KiB including the stack; the ASSERTs at the end
   fail the link when an image breaks them.
   The main stack sits at the BOTTOM of SRAM (0x20000000 + STACK_SIZE growing down): an overflow runs
   into unmapped memory and faults (-> failsafe + watchdog reset) instead of silently corrupting data. */
ENTRY(Reset_Handler)

STACK_SIZE = 2048;
FLASH_BUDGET = 32K;
RAM_BUDGET = 8K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text .text.*) *(.rodata .rodata.*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .stack (NOLOAD) : { . = ALIGN(8); _sstack = .; . = . + STACK_SIZE; . = ALIGN(8); _estack = .; } > RAM
  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(4); _sdata = .; *(.data .data.*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(4); _sbss = .; *(.bss .bss.* COMMON) . = ALIGN(4); _ebss = .; } > RAM
  _flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(FLASH);
  _ram_used = _ebss - ORIGIN(RAM);
}

ASSERT(_flash_used <= FLASH_BUDGET, "seat_ecu: flash budget (32 KiB) exceeded")
ASSERT(_ram_used <= RAM_BUDGET, "seat_ecu: RAM budget (8 KiB incl. stack) exceeded")

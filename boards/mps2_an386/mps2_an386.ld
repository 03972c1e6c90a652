/* The budget is the memory map: FLASH for code and constants, 8 KiB of RAM including the
   stack; the linker refuses an image that does not fit ("region ... overflowed"). The settings
   text lives in a provisioning sector outside the image (as a part's information block would),
   where qemu's loader puts it (tools/mcu.sh). qemu's mps2-an386 has 4 MiB at each address.
   FLASH is the issue's goal, 32 KiB: the image needs 32,576 B (docs/firmware.md). */
MEMORY
{
  FLASH (rx)    : ORIGIN = 0x00000000, LENGTH = 32K
  SETTINGS (r)  : ORIGIN = 0x00010000, LENGTH = 1K
  RAM (rwx)     : ORIGIN = 0x20000000, LENGTH = 8K
}

STACK_SIZE = 1024;  /* the call graph bound (stack_bound.py, checked by the tests) is 960 B */
ENTRY(vimu_reset_handler)

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom = .;
    . = . + STACK_SIZE;
    __stack_top = .;
  } > RAM

  __settings_start = ORIGIN(SETTINGS);
  __settings_size = LENGTH(SETTINGS);

  /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}

/* Memory map of QEMU's mps2-an500 (Arm MPS2 FPGA board, AN500 image: Cortex-M7).
 * FLASH stands for ZBT SSRAM1 at 0 (where the vector table is read from); RAM is limited to
 * 512 KiB of ZBT SSRAM2/3 -- the SRAM budget of an OpenMV H7-class board -- so that an image whose
 * .data + .bss + stack exceed the budget does not link. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
}

ENTRY(Reset_Handler)
__stack_size = DEFINED(__stack_size) ? __stack_size : 32K;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > FLASH

  /* the embedded test vectors, apart so that the size report can tell them from code
     (before .text: an input section goes to the first output section that matches it) */
  .testvectors : { *(.rodata.cvs_vectors) } > FLASH

  .text :
  {
    *(.text .text.*)
    KEEP(*(.init)) KEEP(*(.fini))
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .preinit_array : { __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .; } > FLASH
  .init_array : { __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .; } > FLASH
  .fini_array : { KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) } > FLASH

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    *(.got .got.*)   /* only position-independent code has one; copied like .data */
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*) *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom = .;
    . += __stack_size;
    __stack_top = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) }
}

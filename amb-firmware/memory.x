/* QEMU's MPS2 boards (AN500: Cortex-M7, AN386: Cortex-M4): code memory at
   0x0 and SRAM at 0x20000000, 4 MiB each. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}

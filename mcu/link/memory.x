/* A Cortex-M4F controller of the STM32F4 class, with less than it has:
   256 KiB of flash and 64 KiB of RAM. On qemu's mps2-an386 the flash is the
   code SRAM at 0x0 and the RAM the data SRAM at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}

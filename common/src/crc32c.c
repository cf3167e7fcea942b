#include "adcs/crc32c.h"

/*
 * Nibble-at-a-time table: entry i is the register after shifting the 4-bit
 * value i through the reflected polynomial. 64 bytes, so it costs the AVR's
 * 2 KB of RAM almost nothing (a byte table would take 1 KB), and the M4 still
 * does a frame in a few microseconds. test_crc32c.c rebuilds the table bit by
 * bit and checks it entry by entry.
 */
static const uint32_t crc32c_nibble[16] = {
    0x00000000u, 0x105EC76Fu, 0x20BD8EDEu, 0x30E349B1u, 0x417B1DBCu, 0x5125DAD3u,
    0x61C69362u, 0x7198540Du, 0x82F63B78u, 0x92A8FC17u, 0xA24BB5A6u, 0xB21572C9u,
    0xC38D26C4u, 0xD3D3E1ABu, 0xE330A81Au, 0xF36E6F75u,
};

uint32_t adcs_crc32c_update(uint32_t reg, const uint8_t *data, size_t len)
{
    size_t i;
    for (i = 0; i < len; i++) {
        reg ^= data[i];
        reg = (reg >> 4) ^ crc32c_nibble[reg & 0x0Fu];
        reg = (reg >> 4) ^ crc32c_nibble[reg & 0x0Fu];
    }
    return reg;
}

uint32_t adcs_crc32c(const uint8_t *data, size_t len)
{
    return adcs_crc32c_final(adcs_crc32c_update(ADCS_CRC32C_INIT, data, len));
}

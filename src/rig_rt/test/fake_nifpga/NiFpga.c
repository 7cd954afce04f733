/*
 * The fake's NiFpga.c. NI's NiFpga.c loads NI's driver library at NiFpga_Initialize and
 * forwards every call to it; this one forwards them to the fake FPGA (fake_fpga.cpp, the
 * NiFpgaFake_* entry points of fake_fpga_backend.h). Test code only: never installed.
 */
#include "NiFpga.h"

#include "fake_fpga_backend.h"

NiFpga_Status NiFpga_Initialize(void) { return NiFpgaFake_Initialize(); }

NiFpga_Status NiFpga_Finalize(void) { return NiFpgaFake_Finalize(); }

NiFpga_Status NiFpga_Open(const char* bitfile, const char* signature, const char* resource,
                          uint32_t attribute, NiFpga_Session* session) {
  return NiFpgaFake_Open(bitfile, signature, resource, attribute, session);
}

NiFpga_Status NiFpga_Close(NiFpga_Session session, uint32_t attribute) {
  return NiFpgaFake_Close(session, attribute);
}

NiFpga_Status NiFpga_Run(NiFpga_Session session, uint32_t attribute) {
  return NiFpgaFake_Run(session, attribute);
}

NiFpga_Status NiFpga_Abort(NiFpga_Session session) { return NiFpgaFake_Abort(session); }

NiFpga_Status NiFpga_Reset(NiFpga_Session session) { return NiFpgaFake_Reset(session); }

/* Reads and writes of each type: the register's bits as a 64-bit word, the type checked by
 * the fake against the register's (a read of the wrong type is an error, as a wrong offset
 * would be on the FPGA). */
#define FAKE_READ(Name, Type, Kind)                                                          \
  NiFpga_Status NiFpga_Read##Name(NiFpga_Session session, uint32_t indicator, Type* value) { \
    uint64_t bits = 0;                                                                       \
    NiFpga_Status s;                                                                         \
    if (!value) return NiFpga_Status_InvalidParameter;                                       \
    s = NiFpgaFake_Read(session, indicator, Kind, &bits);                                    \
    if (NiFpga_IsNotError(s)) *value = (Type)bits;                                           \
    return s;                                                                                \
  }
#define FAKE_WRITE(Name, Type, Kind)                                                       \
  NiFpga_Status NiFpga_Write##Name(NiFpga_Session session, uint32_t control, Type value) { \
    return NiFpgaFake_Write(session, control, Kind, (uint64_t)value);                      \
  }

FAKE_READ(Bool, NiFpga_Bool, NiFpgaFake_Bool)
FAKE_READ(I8, int8_t, NiFpgaFake_I8)
FAKE_READ(U8, uint8_t, NiFpgaFake_U8)
FAKE_READ(I16, int16_t, NiFpgaFake_I16)
FAKE_READ(U16, uint16_t, NiFpgaFake_U16)
FAKE_READ(I32, int32_t, NiFpgaFake_I32)
FAKE_READ(U32, uint32_t, NiFpgaFake_U32)
FAKE_READ(I64, int64_t, NiFpgaFake_I64)
FAKE_READ(U64, uint64_t, NiFpgaFake_U64)

FAKE_WRITE(Bool, NiFpga_Bool, NiFpgaFake_Bool)
FAKE_WRITE(I8, int8_t, NiFpgaFake_I8)
FAKE_WRITE(U8, uint8_t, NiFpgaFake_U8)
FAKE_WRITE(I16, int16_t, NiFpgaFake_I16)
FAKE_WRITE(U16, uint16_t, NiFpgaFake_U16)
FAKE_WRITE(I32, int32_t, NiFpgaFake_I32)
FAKE_WRITE(U32, uint32_t, NiFpgaFake_U32)
FAKE_WRITE(I64, int64_t, NiFpgaFake_I64)
FAKE_WRITE(U64, uint64_t, NiFpgaFake_U64)

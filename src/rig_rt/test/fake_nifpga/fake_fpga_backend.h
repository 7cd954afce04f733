/*
 * The fake FPGA's C entry points, the counterpart of NI's driver library behind NiFpga.c:
 * implemented in fake_fpga.cpp over the simulated register map. Test code only.
 */
#ifndef RIG_RT_FAKE_FPGA_BACKEND_H
#define RIG_RT_FAKE_FPGA_BACKEND_H

#include "NiFpga.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The type of a register access. */
typedef enum {
  NiFpgaFake_Bool,
  NiFpgaFake_I8,
  NiFpgaFake_U8,
  NiFpgaFake_I16,
  NiFpgaFake_U16,
  NiFpgaFake_I32,
  NiFpgaFake_U32,
  NiFpgaFake_I64,
  NiFpgaFake_U64
} NiFpgaFake_Kind;

NiFpga_Status NiFpgaFake_Initialize(void);
NiFpga_Status NiFpgaFake_Finalize(void);
NiFpga_Status NiFpgaFake_Open(const char* bitfile, const char* signature, const char* resource,
                              uint32_t attribute, NiFpga_Session* session);
NiFpga_Status NiFpgaFake_Close(NiFpga_Session session, uint32_t attribute);
NiFpga_Status NiFpgaFake_Run(NiFpga_Session session, uint32_t attribute);
NiFpga_Status NiFpgaFake_Abort(NiFpga_Session session);
NiFpga_Status NiFpgaFake_Reset(NiFpga_Session session);
NiFpga_Status NiFpgaFake_Read(NiFpga_Session session, uint32_t reg, NiFpgaFake_Kind kind,
                              uint64_t* bits);
NiFpga_Status NiFpgaFake_Write(NiFpga_Session session, uint32_t reg, NiFpgaFake_Kind kind,
                               uint64_t bits);

#ifdef __cplusplus
}
#endif

#endif /* RIG_RT_FAKE_FPGA_BACKEND_H */

/*
 * A fake of NI's FPGA Interface C API header (NiFpga.h), for rig_rt's tests: the names, types,
 * status codes and signatures of the functions rig_rt's NiFpgaHal calls are those of NI's
 * public documentation of the C API, so that NI's real NiFpga.h and NiFpga.c drop in for these
 * unchanged. The functions are implemented by the fake FPGA (fake_fpga.h), not by NI's driver.
 * Test code only: never installed.
 */
#ifndef __NiFpga_h__
#define __NiFpga_h__

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#define NiFpga_Cpp 1
#define NiFpga_Inline inline
extern "C" {
#else
#define NiFpga_Cpp 0
#define NiFpga_Inline __inline__
#endif

/* A boolean value; either NiFpga_False or NiFpga_True. */
typedef uint8_t NiFpga_Bool;
static const NiFpga_Bool NiFpga_False = 0;
static const NiFpga_Bool NiFpga_True = 1;

/* The result of a call: 0 success, negative errors, positive warnings. */
typedef int32_t NiFpga_Status;
static const NiFpga_Status NiFpga_Status_Success = 0;
static const NiFpga_Status NiFpga_Status_InvalidParameter = -52005;
static const NiFpga_Status NiFpga_Status_ResourceNotFound = -52006;
static const NiFpga_Status NiFpga_Status_ResourceNotInitialized = -52010;
static const NiFpga_Status NiFpga_Status_CommunicationTimeout = -61046;
static const NiFpga_Status NiFpga_Status_CorruptBitfile = -61070;
static const NiFpga_Status NiFpga_Status_BitfileReadError = -63101;
static const NiFpga_Status NiFpga_Status_SignatureMismatch = -63106;
static const NiFpga_Status NiFpga_Status_HardwareFault = -63150;
static const NiFpga_Status NiFpga_Status_InvalidResourceName = -63192;
static const NiFpga_Status NiFpga_Status_InvalidSession = -63195;

static NiFpga_Inline NiFpga_Bool NiFpga_IsError(const NiFpga_Status status) {
  return status < NiFpga_Status_Success ? NiFpga_True : NiFpga_False;
}

static NiFpga_Inline NiFpga_Bool NiFpga_IsNotError(const NiFpga_Status status) {
  return status >= NiFpga_Status_Success ? NiFpga_True : NiFpga_False;
}

/* Keeps the first error; a warning or an error replaces a success. */
static NiFpga_Inline NiFpga_Status NiFpga_MergeStatus(NiFpga_Status* const status,
                                                      const NiFpga_Status newStatus) {
  if (!status) return NiFpga_Status_InvalidParameter;
  if (NiFpga_IsNotError(*status) && (*status == NiFpga_Status_Success || NiFpga_IsError(newStatus)))
    *status = newStatus;
  return *status;
}

NiFpga_Status NiFpga_Initialize(void);
NiFpga_Status NiFpga_Finalize(void);

/* A handle to an FPGA session. */
typedef uint32_t NiFpga_Session;

typedef enum { NiFpga_OpenAttribute_NoRun = 1 } NiFpga_OpenAttribute;
NiFpga_Status NiFpga_Open(const char* bitfile, const char* signature, const char* resource,
                          uint32_t attribute, NiFpga_Session* session);

typedef enum { NiFpga_CloseAttribute_NoResetIfLastSession = 1 } NiFpga_CloseAttribute;
NiFpga_Status NiFpga_Close(NiFpga_Session session, uint32_t attribute);

typedef enum { NiFpga_RunAttribute_WaitUntilDone = 1 } NiFpga_RunAttribute;
NiFpga_Status NiFpga_Run(NiFpga_Session session, uint32_t attribute);
NiFpga_Status NiFpga_Abort(NiFpga_Session session);
NiFpga_Status NiFpga_Reset(NiFpga_Session session);

NiFpga_Status NiFpga_ReadBool(NiFpga_Session session, uint32_t indicator, NiFpga_Bool* value);
NiFpga_Status NiFpga_ReadI8(NiFpga_Session session, uint32_t indicator, int8_t* value);
NiFpga_Status NiFpga_ReadU8(NiFpga_Session session, uint32_t indicator, uint8_t* value);
NiFpga_Status NiFpga_ReadI16(NiFpga_Session session, uint32_t indicator, int16_t* value);
NiFpga_Status NiFpga_ReadU16(NiFpga_Session session, uint32_t indicator, uint16_t* value);
NiFpga_Status NiFpga_ReadI32(NiFpga_Session session, uint32_t indicator, int32_t* value);
NiFpga_Status NiFpga_ReadU32(NiFpga_Session session, uint32_t indicator, uint32_t* value);
NiFpga_Status NiFpga_ReadI64(NiFpga_Session session, uint32_t indicator, int64_t* value);
NiFpga_Status NiFpga_ReadU64(NiFpga_Session session, uint32_t indicator, uint64_t* value);

NiFpga_Status NiFpga_WriteBool(NiFpga_Session session, uint32_t control, NiFpga_Bool value);
NiFpga_Status NiFpga_WriteI8(NiFpga_Session session, uint32_t control, int8_t value);
NiFpga_Status NiFpga_WriteU8(NiFpga_Session session, uint32_t control, uint8_t value);
NiFpga_Status NiFpga_WriteI16(NiFpga_Session session, uint32_t control, int16_t value);
NiFpga_Status NiFpga_WriteU16(NiFpga_Session session, uint32_t control, uint16_t value);
NiFpga_Status NiFpga_WriteI32(NiFpga_Session session, uint32_t control, int32_t value);
NiFpga_Status NiFpga_WriteU32(NiFpga_Session session, uint32_t control, uint32_t value);
NiFpga_Status NiFpga_WriteI64(NiFpga_Session session, uint32_t control, int64_t value);
NiFpga_Status NiFpga_WriteU64(NiFpga_Session session, uint32_t control, uint64_t value);

#ifdef __cplusplus
}
#endif

#endif /* __NiFpga_h__ */

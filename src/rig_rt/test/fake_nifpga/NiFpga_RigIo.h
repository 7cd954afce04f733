/*
 * A fake of the header NI's FPGA Interface C API Generator writes for the rig's FPGA VI
 * ("RigIo"): the bitfile name, its signature and the register offsets of the front-panel items
 * of the register map (doc/rig_rt.md, "FPGA register map"). The offsets are the fake FPGA's; a
 * real VI's generated header has its own, and its own signature. Test code only.
 */
#ifndef __NiFpga_RigIo_h__
#define __NiFpga_RigIo_h__

#include "NiFpga.h"

#define NiFpga_RigIo_Bitfile "NiFpga_RigIo.lvbitx"

/* The fake bitfile (a `key: value` file, fake_fpga.h) must carry this signature. */
static const char* const NiFpga_RigIo_Signature = "FAKE0RIGIO0SIGNATURE0000000000A1";

typedef enum {
  NiFpga_RigIo_IndicatorBool_EstopPressed = 0x18012,
  NiFpga_RigIo_IndicatorBool_ServoFault = 0x18016,
  NiFpga_RigIo_IndicatorBool_EncoderFault = 0x1801A,
  NiFpga_RigIo_IndicatorBool_AngleFault = 0x1801E
} NiFpga_RigIo_IndicatorBool;

typedef enum {
  NiFpga_RigIo_IndicatorU16_Psi1Raw = 0x18022,
  NiFpga_RigIo_IndicatorU16_Psi2Raw = 0x18026
} NiFpga_RigIo_IndicatorU16;

typedef enum {
  NiFpga_RigIo_IndicatorI32_EncoderCounts = 0x18028,
  NiFpga_RigIo_IndicatorI32_BeltSpeed = 0x1802C
} NiFpga_RigIo_IndicatorI32;

typedef enum { NiFpga_RigIo_IndicatorU32_FpgaTick = 0x18030 } NiFpga_RigIo_IndicatorU32;

typedef enum { NiFpga_RigIo_ControlBool_ServoEnable = 0x18036 } NiFpga_RigIo_ControlBool;

typedef enum { NiFpga_RigIo_ControlU16_ServoPulse = 0x1803A } NiFpga_RigIo_ControlU16;

typedef enum { NiFpga_RigIo_ControlU32_RtHeartbeat = 0x1803C } NiFpga_RigIo_ControlU32;

#endif /* __NiFpga_RigIo_h__ */

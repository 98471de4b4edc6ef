/* A stand-in for Windows' bcryptprimitives.dll, for the tests under wine only (never shipped).
 *
 * Rust's std on Windows 10+ takes its random bytes (HashMap's seed) from ProcessPrng in
 * bcryptprimitives.dll, which wine 8.0 does not provide, so no Rust DLL loads under it. This
 * DLL, placed next to the test driver, exports ProcessPrng over advapi32's RtlGenRandom
 * (SystemFunction036), which wine has. Windows itself has the real DLL: the FMUs need nothing.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}

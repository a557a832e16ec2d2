/* Test-only stand-in for bcryptprimitives.dll, which Wine 8.0 lacks and the Rust >= 1.78
 * standard library imports (ProcessPrng, for HashMap keys). It lives in the test's own
 * folder beside fmu_run.exe, never in an FMU: the shipped DLLs import the real one that
 * every Windows 10 has. RtlGenRandom (advapi32's SystemFunction036) gives the bytes. */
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

#pragma once
// RCBC_SEED_OFFSET shifts the seeds of the calibrated learning tests: build with
// -DRCBC_SEED_OFFSET=k to re-run them on other seeds.
#ifndef RCBC_SEED_OFFSET
#define RCBC_SEED_OFFSET 0
#endif

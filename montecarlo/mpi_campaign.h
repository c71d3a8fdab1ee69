/* mpi_campaign.h: `droprig campaign ... --mpi`, one campaign over the ranks of an MPI job
 * (mpirun, srun), built with -DDROPRIG_MPI=ON (without it --mpi is refused, exit 2).
 *
 * Rank 0 is the single-process campaign of campaign_run.c (dr_campaign_execute_remote): it
 * holds the lock, the journal and OUT.h5, prints progress and messages, and runs trials on
 * --threads threads beside one service thread. Ranks 1..N-1 hold no file: each runs
 * --threads trial threads and one service thread that asks rank 0 for trial indices
 * (2 x threads at a time, more as they finish: dynamic sharing however the costs differ)
 * and sends back the packed rows and stored series, several per message. A row is a pure
 * function of (campaign, index), rows are journalled as they come and the file is sorted by
 * index, so /trials is bit-identical to `--threads 1` for any ranks x threads.
 *
 * Every rank reads the campaign file (a shared file system, as on any cluster); rank 0
 * broadcasts a checksum of what it loaded and a rank that loaded something else fails the
 * start (exit 2). Failure of any rank fails the job: a rank that cannot go on sends its
 * message to rank 0; a rank that dies is killed with the job by mpirun/srun, and a rank
 * that goes silent while it holds trials (no message for DROPRIG_MPI_TIMEOUT s, default
 * 120; ranks send a heartbeat every 5 s) fails the run on rank 0. Either way rank 0 syncs
 * the journal and writes a checkpoint, and `--mpi --resume` (any number of ranks) goes on.
 * SIGINT/SIGTERM (mpirun and srun forward them to every rank) end as a single run does. */
#ifndef DR_MPI_CAMPAIGN_H
#define DR_MPI_CAMPAIGN_H
#include "campaign.h"

/* 1 when this droprig was built with MPI */
int dr_mpi_built(void);
/* the whole `campaign --mpi` command on this rank: MPI_Init, load (every rank), run,
 * MPI_Finalize. Messages on stderr (rank 0, or the rank with the fault). Returns the exit
 * code (DR_CAMPAIGN_*). o->out_path is the output. */
dr_rc dr_mpi_campaign_main(const char *cfg, const dr_campaign_overrides *ov, const dr_campaign_run_opts *o);

#endif

# Snakemake 7 profile for a Slurm cluster (Snakemake's own Slurm executor, --slurm):
#   snakemake -s workflow/Snakefile -d OUT --profile workflow/profiles/slurm \
#     --config collection=/shared/shoots relume=/shared/relume/build/bin/relume
# Each job becomes one sbatch job with --cpus-per-task = the rule's threads, --mem = its mem_mb
# and -t = its runtime (minutes), all from the shoot's relume.toml [workflow] table or the
# workflow's defaults. OUT, the collection and relume must be on a file system the nodes share.
slurm: true
jobs: 100                  # jobs queued at once
latency-wait: 60           # seconds to wait for outputs to appear on the shared file system
rerun-incomplete: true
keep-going: true           # one shoot's failure does not stop the others
printshellcmds: true
default-resources:
  - runtime=60
  - mem_mb=4000
  # Uncomment and fill in for your site (without them Snakemake guesses the account from
  # sacct and uses the cluster's default partition):
  # - slurm_account=my_account
  # - slurm_partition=compute

# Snakemake 7 profile for Slurm through plain sbatch (--cluster), for sites where Snakemake's
# own Slurm executor (profiles/slurm) cannot query sacct. Same resources, same use:
#   snakemake -s workflow/Snakefile -d OUT --profile workflow/profiles/slurm-sbatch --config ...
cluster: >-
  mkdir -p slurm-logs &&
  sbatch --parsable --job-name=relume-{rule}-{wildcards.shoot}
  --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime}
  --output=slurm-logs/{rule}-{wildcards.shoot}-%j.log
cluster-cancel: scancel
jobs: 100
latency-wait: 60
rerun-incomplete: true
keep-going: true
printshellcmds: true
default-resources:
  - runtime=60
  - mem_mb=4000

"""Snakemake with its S3 remote provider answering "not there" offline.

The Kubernetes profile moves files through S3; there is neither a bucket nor a network here, so
the dry run of that profile (tests/workflow/dry_run.sh) runs Snakemake with every remote file
missing, which is what a fresh bucket says. Everything else is Snakemake as installed.
"""
import sys

import snakemake
import snakemake.remote.S3 as s3

s3.RemoteObject.exists = lambda self: False
s3.RemoteObject.mtime = lambda self: 0
s3.RemoteObject.size = lambda self: 0

if __name__ == "__main__":
    sys.exit(snakemake.main(sys.argv[1:]))

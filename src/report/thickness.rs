//! `reports/thickness_bands.svg`: thickness bands against the paper and independent estimates.

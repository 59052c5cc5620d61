"""Small I/O pieces shared by the stages: fast PNG, atomic output folders."""

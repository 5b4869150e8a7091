"""Linear stability analysis of drake_coop closed loops and Jain's OSCM on the live plant."""

# Filled in by the engineer who owns this folder.

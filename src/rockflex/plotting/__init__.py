"""Every matplotlib figure rockflex draws. Takes results as data (a Response, a Dataset)
and imports nothing above ``io``; matplotlib is imported where a figure is drawn."""

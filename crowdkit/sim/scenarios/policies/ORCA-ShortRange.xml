<?xml version="1.0" encoding="utf-8"?>
<Policies>
	<Policy id="0" OptimizationMethod="global" RelaxationTime="0">
		<costfunction range="2" name="ORCA" timeHorizon="5" />
	</Policy>
</Policies>

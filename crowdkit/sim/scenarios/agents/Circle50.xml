<?xml version="1.0" encoding="utf-8"?>
<Agents>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="12.0000" y="0.0202" />
		<goal x="-12.0000" y="-0.0202" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.9059" y="1.5002" />
		<goal x="-11.9059" y="-1.5002" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.6268" y="2.9696" />
		<goal x="-11.6268" y="-2.9696" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.1485" y="4.4398" />
		<goal x="-11.1485" y="-4.4398" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="10.5238" y="5.7663" />
		<goal x="-10.5238" y="-5.7663" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="9.7091" y="7.0521" />
		<goal x="-9.7091" y="-7.0521" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="8.7347" y="8.2283" />
		<goal x="-8.7347" y="-8.2283" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.6673" y="9.2311" />
		<goal x="-7.6673" y="-9.2311" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="6.4193" y="10.1387" />
		<goal x="-6.4193" y="-10.1387" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5.1031" y="10.8609" />
		<goal x="-5.1031" y="-10.8609" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="3.7289" y="11.4059" />
		<goal x="-3.7289" y="-11.4059" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.2269" y="11.7916" />
		<goal x="-2.2269" y="-11.7916" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.7611" y="11.9758" />
		<goal x="-0.7611" y="-11.9758" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-0.7417" y="11.9771" />
		<goal x="0.7417" y="-11.9771" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.2716" y="11.7830" />
		<goal x="2.2716" y="-11.7830" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-3.6897" y="11.4187" />
		<goal x="3.6897" y="-11.4187" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.1115" y="10.8569" />
		<goal x="5.1115" y="-10.8569" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-6.4436" y="10.1232" />
		<goal x="6.4436" y="-10.1232" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.6306" y="9.2614" />
		<goal x="7.6306" y="-9.2614" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.7584" y="8.2031" />
		<goal x="8.7584" y="-8.2031" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.7099" y="7.0510" />
		<goal x="9.7099" y="-7.0510" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.5062" y="5.7983" />
		<goal x="10.5062" y="-5.7983" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.1659" y="4.3958" />
		<goal x="11.1659" y="-4.3958" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.6202" y="2.9953" />
		<goal x="11.6202" y="-2.9953" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.9043" y="1.5121" />
		<goal x="11.9043" y="-1.5121" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-12.0000" y="-0.0223" />
		<goal x="12.0000" y="0.0223" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.9081" y="-1.4827" />
		<goal x="11.9081" y="1.4827" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.6214" y="-2.9904" />
		<goal x="11.6214" y="2.9904" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-11.1525" y="-4.4296" />
		<goal x="11.1525" y="4.4296" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-10.5271" y="-5.7603" />
		<goal x="10.5271" y="5.7603" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-9.6973" y="-7.0684" />
		<goal x="9.6973" y="7.0684" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-8.7483" y="-8.2138" />
		<goal x="8.7483" y="8.2138" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-7.6623" y="-9.2352" />
		<goal x="7.6623" y="9.2352" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-6.4097" y="-10.1447" />
		<goal x="6.4097" y="10.1447" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-5.1227" y="-10.8516" />
		<goal x="5.1227" y="10.8516" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-3.7123" y="-11.4113" />
		<goal x="3.7123" y="11.4113" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-2.2284" y="-11.7913" />
		<goal x="2.2284" y="11.7913" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="-0.7764" y="-11.9749" />
		<goal x="0.7764" y="11.9749" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="0.7636" y="-11.9757" />
		<goal x="-0.7636" y="11.9757" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="2.2579" y="-11.7857" />
		<goal x="-2.2579" y="11.7857" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="3.6866" y="-11.4197" />
		<goal x="-3.6866" y="11.4197" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="5.1282" y="-10.8490" />
		<goal x="-5.1282" y="10.8490" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="6.4257" y="-10.1346" />
		<goal x="-6.4257" y="10.1346" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="7.6382" y="-9.2552" />
		<goal x="-7.6382" y="9.2552" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="8.7640" y="-8.1971" />
		<goal x="-8.7640" y="8.1971" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="9.6978" y="-7.0677" />
		<goal x="-9.6978" y="7.0677" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="10.5155" y="-5.7813" />
		<goal x="-10.5155" y="5.7813" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.1640" y="-4.4006" />
		<goal x="-11.1640" y="4.4006" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.6171" y="-3.0073" />
		<goal x="-11.6171" y="3.0073" />
		<Policy id="0" />
	</Agent>
	<Agent rad="0.3" pref_speed="1.3" max_speed="1.6">
		<pos x="11.9071" y="-1.4905" />
		<goal x="-11.9071" y="1.4905" />
		<Policy id="0" />
	</Agent>
</Agents>
